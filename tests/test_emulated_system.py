"""The main job as users run it: the whole twin on the virtual LX-16A bus, recorded, compared."""

from __future__ import annotations

import json
import math
from pathlib import Path

from rosbags.highlevel import AnyReader

from tests.support import ProcessGroup
from worm_analysis.loop_health import DIAGNOSTICS, MIN_REAL_TIME_FACTOR, twin_loop
from worm_bag.reader import read_bag
from worm_dds.typestore import typestore
from worm_sim.config import TwinConfig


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
    code = demo.wait(240)
    # The cause first: a twin that fell behind real time makes every figure below wrong.
    loop = twin_loop(read_bag(out / 'bag', {DIAGNOSTICS}))
    assert loop is not None and loop.windows >= 5, 'no twin loop diagnostics in the bag'
    assert loop.dropped_s == 0.0, f'the twin dropped {loop.dropped_s} s of simulated time'
    assert loop.real_time_factor_min >= MIN_REAL_TIME_FACTOR, (
        f'twin real-time factor {loop.real_time_factor_min:.3f} in its worst window')
    assert code == 0, demo.output
    report = json.loads((out / 'report.json').read_text())
    assert report['valid'] and report['twin']['dropped_s'] == 0.0

    assert math.degrees(report['joints']['rms_total_rad']) < TRACKING_RMS_DEG
    assert report['error_convention'] == 'twin - hardware'
    controller = report['controllers']['hardware'][0]
    assert math.degrees(controller['rms_total_rad']) < TRACKING_RMS_DEG

    # The robot has no odometry of its own: the displacement is the twin's.
    assert set(report['displacement']) == {'twin'}
    per_cycle = [100 * d for d in report['displacement']['twin']['per_cycle_m']]
    assert len(per_cycle) == 2
    lo, hi = CYCLE_BAND_CM
    assert all(lo < d < hi for d in per_cycle), per_cycle
    lo, hi = MEAN_BAND_CM
    assert lo < sum(per_cycle) / len(per_cycle) < hi, per_cycle

    with AnyReader([out / 'bag'], default_typestore=typestore()) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        twin = [c for c in reader.connections if c.topic == '/worm/twin/joint_states']
        stamps = [t for _, t, _ in reader.messages(connections=twin)]
        status = [c for c in reader.connections if c.topic == '/worm/gait/status']
        running = [t for c, t, raw in reader.messages(connections=status)
                   if reader.deserialize(raw, c.msgtype).state == 1]
        hardware = [c for c in reader.connections if c.topic == '/worm/joint_states']
        in_gait = sum(1 for _ in reader.messages(connections=hardware, start=running[0],
                                                 stop=running[-1]))
    missing = EXPECTED_TOPICS - {t for t, n in counts.items() if n > 0}
    assert not missing, f'topics missing from the bag: {sorted(missing)}'
    # The twin published at its rate: over the whole run, at least 95 % of the samples due.
    twin_rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
    assert twin_rate >= 0.95 * TwinConfig().publish_rate, f'twin at {twin_rate:.1f} Hz'
    # The recorder had the hardware's joint states from the gait's start. The bus reads 50 Hz;
    # the demo's own watching, then the recorder's look at the graph every 0.1 s under rclpy,
    # took enough CPU to bring it to 43.6-47.9 Hz; 49.2-50.5 Hz since. The band is 90 % (a
    # busy host), the figure is printed.
    gait_rate = in_gait / ((running[-1] - running[0]) * 1e-9)
    print(f'joint_states in the bag at {gait_rate:.1f} Hz in the gait')
    assert gait_rate >= 0.9 * 50.0, f'joint_states in the bag at {gait_rate:.1f} Hz in the gait'
    assert len(list((out / 'plots').glob('*.png'))) >= 4
