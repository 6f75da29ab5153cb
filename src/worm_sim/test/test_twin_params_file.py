"""config/twin.yaml lists every parameter of the twin node, with its default and runtime marks."""

from __future__ import annotations

import math
from pathlib import Path
import re
from typing import Any

import yaml

from worm_sim.twin_params import PARAMETERS


CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'twin.yaml'


def _flat(tree: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(_flat(value, f'{prefix}{key}.'))
        else:
            out[prefix + key] = value
    return out


def _same(value: Any, default: Any) -> bool:
    if isinstance(default, float) and not isinstance(default, bool):
        return isinstance(value, float) and math.isclose(value, default)
    if isinstance(default, (list, tuple)):
        return len(value) == len(default) and all(
            _same(v, d) for v, d in zip(value, default, strict=True))
    return bool(value == default)


def test_params_file_lists_every_parameter_with_its_default() -> None:
    params = _flat(yaml.safe_load(CONFIG.read_text())['/**/twin']['ros__parameters'])
    assert list(params) == [p.name for p in PARAMETERS]
    for p in PARAMETERS:
        assert _same(params[p.name], p.default), (p.name, params[p.name], p.default)


def test_params_file_marks_exactly_the_runtime_parameters() -> None:
    marked = {m.group(1) for m in re.finditer(r'^\s+(\w+):[^#\n]*# runtime;', CONFIG.read_text(),
                                              re.MULTILINE)}
    assert marked == {p.name for p in PARAMETERS if not p.read_only}
