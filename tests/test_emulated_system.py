"""The main job as users run it: the whole twin on the virtual LX-16A bus, recorded, compared."""

from __future__ import annotations

import json
import math
from pathlib import Path

from rosbags.highlevel import AnyReader

from tests.support import ProcessGroup
from worm_common.interfaces import typestore


#: Joint tracking error bound (RMS over all joints of twin vs hardware, and controller) [deg].
TRACKING_RMS_DEG = 3.0
#: Head displacement per 2 cm cycle on wood: each cycle, and their mean [cm]. A single cycle
#: scatters (the A -> B two-anchor contest, docs/bringup.md: 1.09-1.69 cm measured).
CYCLE_BAND_CM = (0.8, 2.3)
MEAN_BAND_CM = (1.2, 2.0)
EXPECTED_TOPICS = {
    '/worm/joint_states', '/worm/joint_commands', '/worm/joint_setpoints', '/worm/gait/status',
    '/worm/gait/command', '/worm/controller/state', '/worm/servo_states', '/worm/range',
    '/worm/twin/joint_states', '/worm/twin/odom', '/worm/twin/divergence', '/diagnostics', '/tf',
}


def test_demo_runs_two_cycles_and_reports(procs: ProcessGroup, tmp_path: Path) -> None:
    out = tmp_path / 'demo'
    demo = procs.worm('demo', 'demo', '--cycles', '2', '--out', str(out))
    assert demo.wait(240) == 0, demo.output
    report = json.loads((out / 'report.json').read_text())

    assert math.degrees(report['joints']['rms_total_rad']) < TRACKING_RMS_DEG
    controller = report['controllers']['a'][0]
    assert math.degrees(controller['rms_total_rad']) < TRACKING_RMS_DEG

    per_cycle = [100 * d for d in report['displacement']['a']['per_cycle_m']]
    assert len(per_cycle) == 2
    lo, hi = CYCLE_BAND_CM
    assert all(lo < d < hi for d in per_cycle), per_cycle
    lo, hi = MEAN_BAND_CM
    assert lo < sum(per_cycle) / len(per_cycle) < hi, per_cycle

    with AnyReader([out / 'bag'], default_typestore=typestore()) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    missing = EXPECTED_TOPICS - {t for t, n in counts.items() if n > 0}
    assert not missing, f'topics missing from the bag: {sorted(missing)}'
    assert len(list((out / 'plots').glob('*.png'))) >= 4
