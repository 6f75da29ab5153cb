"""The Table 6.1 figure docs/sim.md states is the one the experiment gives today."""

from __future__ import annotations

from pathlib import Path
import re

import pytest

from worm_gait.transitions import Transition
from worm_sim.experiments import mean_abs_error, steps_table


SIM_MD = Path(__file__).resolve().parents[3] / 'docs' / 'sim.md'


def _stated_mean_cm() -> float:
    text = SIM_MD.read_text(encoding='utf-8')
    match = re.search(r'met by `anchored`\*\*: [0-9.]+ cm \(([0-9.]+)\) over', text)
    assert match, 'docs/sim.md no longer states the anchored Table 6.1 mean as expected'
    return float(match.group(1))


@pytest.mark.skipif(not SIM_MD.is_file(), reason='docs/ are not installed with the package')
def test_the_anchored_table_6_1_mean_in_the_docs_is_what_the_experiment_gives() -> None:
    rows = steps_table('wood', 3, 1.0, transition=Transition.ANCHORED)
    ours, _ = mean_abs_error(rows)
    assert 100 * ours == pytest.approx(_stated_mean_cm(), abs=5e-5)
