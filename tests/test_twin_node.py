"""The twin node as a process in its three modes, its loop bookkeeping, and its refusals."""

from __future__ import annotations

import json
import math
from pathlib import Path
import signal
import subprocess
import sys
from typing import Any

import pytest

from tests.support import Proc, ProcessGroup, wait_record
from worm_common import ros
from worm_sim.errors import CommandError, SimConfigError
from worm_sim.health import loop_health
from worm_sim.twin_loop import TickLoop
from worm_sim.twin_messages import joint_vector
from worm_sim.twin_params import config_from


NODES = Path(__file__).parent / 'nodes'
PROBE = NODES / 'sim_probe.py'
PARAM_CHECK = NODES / 'param_check.py'
NAMES = ['joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5']
POSE = [0.0, 0.3, -0.3, 0.0, 0.0]
Record = dict[str, Any]


def near(values: list[float], target: list[float], tol: float) -> bool:
    return len(values) == len(target) and all(
        abs(v - t) <= tol for v, t in zip(values, target, strict=True))


def status(rec: Record, suffix: str) -> Record | None:
    return next((s for s in rec['status'] if s['name'].endswith(suffix)), None)


def twin(procs: ProcessGroup, *params: str) -> Proc:
    args = [a for p in params for a in ('-p', p)]
    proc = procs.worm('twin', 'run', 'worm_sim', 'twin', '--ros-args', '-r', '__ns:=/worm',
                      *args)
    proc.wait_for('twin up', timeout=20)
    return proc


def probe(procs: ProcessGroup, *params: str) -> Proc:
    args = [a for p in params for a in ('-p', p)]
    return procs.python('probe', PROBE, '--ros-args', '-r', '__ns:=/worm', *args)


# --- the process, mode by mode ----------------------------------------------------------------

def test_sim_mode_follows_commands_reads_the_box_and_exits_zero_on_sigterm(
        procs: ProcessGroup, tmp_path: Path) -> None:
    scene = tmp_path / 'scene.yaml'
    scene.write_text('obstacles:\n  - {name: box, size: [0.02, 0.4, 0.2], '
                     'position: [0.31, 0.0, 0.1]}\n')
    node = twin(procs, f'scene:={scene}')
    p = probe(procs, f'command:={POSE}')
    joints = wait_record(p, 'joint_states', lambda r: near(r['position'], POSE, 2e-3))
    assert joints['name'] == NAMES
    rng = wait_record(p, 'range')
    assert rng['frame_id'] == 'range_link' and rng['radiation_type'] == 0
    assert rng['range'] == pytest.approx(0.30, abs=0.01)
    assert rng['field_of_view'] == pytest.approx(math.radians(15), rel=1e-6)
    assert (rng['min_range'], rng['max_range']) == pytest.approx((0.02, 4.0))
    odom = wait_record(p, 'odom')
    assert (odom['frame_id'], odom['child_frame_id']) == ('odom', 'base_link')
    tf = wait_record(p, '/tf')
    assert (tf['frame_id'], tf['child_frame_id']) == ('odom', 'base_link')
    diag = wait_record(p, '/diagnostics', lambda r: int(
        status(r, 'simulation')['values']['ticks']) > 40)    # 50 Hz: a 1 s window's ticks
    sim = status(diag, 'simulation')
    assert sim['level'] == 0 and float(sim['values']['real_time_factor']) > 0.8
    assert not [r for r in p.lines if '"topic": "twin/' in r]
    node.signal(signal.SIGTERM)
    assert node.wait() == 0
    assert 'Traceback' not in node.output


def test_shadow_mode_drives_the_sim_to_the_measured_joints(procs: ProcessGroup) -> None:
    measured = [0.2, -0.3, 0.2, -0.1, 0.1]
    twin(procs, 'mode:=shadow')
    p = probe(procs, f'hardware:={measured}')
    start = wait_record(p, 'odom')
    wait_record(p, 'twin/joint_states', lambda r: near(r['position'], measured, 2e-3))
    moved = wait_record(p, 'odom', lambda r: r['wall'] > start['wall'] + 0.5)
    assert math.dist(moved['orientation'], start['orientation']) > 1e-3
    assert wait_record(p, 'range')['range'] == math.inf     # nothing ahead, REP 117
    assert not [r for r in p.lines if '"topic": "joint_states"' in r]


def test_twin_mode_reports_an_offset_hardware_joint_and_warns(procs: ProcessGroup) -> None:
    offset = [0.0, 0.2, 0.0, 0.0, 0.0]
    hardware = [q + o for q, o in zip(POSE, offset, strict=True)]
    twin(procs, 'mode:=twin')
    p = probe(procs, f'command:={POSE}', f'hardware:={hardware}')
    wait_record(p, 'twin/joint_states', lambda r: near(r['position'], POSE, 2e-3))
    div = wait_record(p, 'twin/divergence', lambda r: near(r['error'], [-o for o in offset],
                                                             5e-3))
    assert div['name'] == NAMES and div['window'] == pytest.approx(2.0)
    assert div['max_total'] >= 0.2 - 5e-3
    diag = wait_record(p, '/diagnostics', lambda r: (status(r, 'divergence') or {}).get(
        'level') == 1)
    assert 'twin diverges' in status(diag, 'divergence')['message']
    assert wait_record(p, 'twin/odom')['frame_id'] == 'odom'
    wait_record(p, 'range')
    paced = wait_record(p, 'twin/divergence', lambda r: r['real_time_factor'] > 0.99)
    assert paced['keeping_time'] and paced['dropped'] == 0.0


def test_a_twin_behind_real_time_says_so_on_divergence_and_diagnostics(
        procs: ProcessGroup) -> None:
    # 5 kHz x 500 iterations is more physics than one core runs in real time; a small catch-up
    # keeps each tick short, so the twin drops time at once instead of catching up for seconds.
    twin(procs, 'mode:=twin', 'physics_rate:=5000.0', 'solver_iterations:=500',
         'solver_residual_threshold:=1e-7', 'max_catch_up:=0.02')
    p = probe(procs, f'command:={POSE}', f'hardware:={POSE}')
    div = wait_record(p, 'twin/divergence', lambda r: not r['keeping_time'], timeout=30)
    assert div['real_time_factor'] < 0.99 and div['dropped'] > 0.0
    diag = wait_record(p, '/diagnostics', lambda r: 'behind real time' in (
        status(r, 'divergence') or {}).get('message', ''), timeout=30)
    assert status(diag, 'divergence')['level'] == 1
    assert 'falling behind real time' in status(diag, 'simulation')['message']


def test_commands_naming_an_unknown_joint_are_refused_and_reported(
        procs: ProcessGroup) -> None:
    twin(procs)
    bad = ['joint_1', 'bogus', 'joint_3', 'joint_4', 'joint_5']
    p = probe(procs, f'command:={POSE}', f'names:={bad}')
    diag = wait_record(p, '/diagnostics', lambda r: int(
        status(r, 'simulation')['values']['refused_messages']) > 0)
    sim = status(diag, 'simulation')
    assert sim['level'] == 1 and "unknown joint(s) ['bogus']" in sim['values']['last_refusal']
    joints = wait_record(p, 'joint_states')
    assert near(joints['position'], [0.0] * 5, 1e-3)


def test_as_fast_as_possible_publishes_clock_ahead_of_the_wall(procs: ProcessGroup) -> None:
    twin(procs, 'real_time:=false', 'physics_rate:=240.0', 'solver_iterations:=20',
         'publish_rate:=60.0')
    p = probe(procs)
    first = wait_record(p, '/clock')
    later = wait_record(p, '/clock', lambda r: r['wall'] > first['wall'] + 1.0)
    factor = (later['ns'] - first['ns']) * 1e-9 / (later['wall'] - first['wall'])
    assert factor > 1.5
    joints = wait_record(p, 'joint_states')
    assert joints['stamp'] < 10_000 * 1e9           # sim time from 0, not the epoch


def test_unknown_surface_fails_at_startup_with_the_reason(procs: ProcessGroup) -> None:
    node = procs.worm('twin', 'run', 'worm_sim', 'twin', '--ros-args', '-p', 'surface:=concrete')
    assert node.wait() == 1
    assert "unknown surface 'concrete'; presets: paper, rugged_fabric" in node.output
    assert 'Traceback' not in node.output


def test_runtime_updates_are_validated_and_read_only_ones_refused(procs: ProcessGroup) -> None:
    check = procs.python('check', PARAM_CHECK, 'worm_sim.twin_node:TwinNode',
                         'divergence_threshold=0.1',
                         'divergence_threshold=-1.0', 'publish_rate=5000.0',
                         'surface="paper"', '--ros-args', '-p', 'mode:=twin')
    assert check.wait() == 0, check.output
    results = [json.loads(line) for line in check.lines if line.startswith('{')]
    ok, negative, too_fast, read_only = results
    assert ok['successful'] and ok['value'] == 0.1
    assert not negative['successful'] and 'divergence_threshold -1.0' in negative['reason']
    assert negative['value'] == 0.1
    assert not too_fast['successful'] and 'publish_rate 5000.0' in too_fast['reason']
    assert not read_only['successful'] and 'read-only' in read_only['reason']


def test_worm_param_set_reaches_the_running_node_and_bad_values_are_refused(
        procs: ProcessGroup) -> None:
    twin(procs, 'mode:=twin')
    bad = procs.worm('bad', 'param', 'set', '/worm/twin', 'divergence_window', '-2.0')
    # worm param exits 1 on a refusal; under rclpy it hands over to ros2 param, which exits 0.
    assert bad.wait() in ((0, 1) if ros.BACKEND == 'rclpy' else (1,))
    assert 'divergence_window -2.0 must be a finite number > 0' in bad.output
    good = procs.worm('good', 'param', 'set', '/worm/twin', 'divergence_window', '1.5')
    assert good.wait() == 0, good.output
    p = probe(procs, f'command:={POSE}', f'hardware:={POSE}')
    assert wait_record(p, 'twin/divergence')['window'] == pytest.approx(1.5)


def test_worm_sim_verb_module_imports_without_pybullet() -> None:
    code = "import sys, worm_sim.verbs.sim; print('pybullet' in sys.modules)"
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == 'False' and 'pybullet build time' not in out.stdout


# --- the glue, in process ---------------------------------------------------------------------

def test_real_time_loop_runs_exactly_the_elapsed_steps_whatever_the_jitter() -> None:
    loop = TickLoop(1000.0, 100.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    now, total = 5.0, 0
    for jitter in [0.0, 0.013, 0.004, 0.0101, 0.0099, 0.02, 0.0005] * 20:
        now += jitter
        steps = loop.steps_due(now)
        loop.done(steps, 0.001)
        total += steps
    assert total == math.floor((now - 5.0) * 1000 + 1e-6) and loop.dropped == 0


def test_real_time_loop_drops_a_backlog_beyond_catch_up_and_counts_it() -> None:
    loop = TickLoop(1000.0, 100.0, max_catch_up=0.1, wall=lambda: 0.0, cpu=lambda: 0.0)
    loop.done(loop.steps_due(0.0), 0.0)
    assert loop.steps_due(1.0) == 100
    assert loop.dropped == pytest.approx(0.9)
    loop.done(100, 0.5)
    assert loop.steps_due(1.01) == 10 and loop.overruns == 1


def test_real_time_loop_reanchors_when_the_clock_jumps_back() -> None:
    loop = TickLoop(1000.0, 100.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    loop.steps_due(10.0)
    loop.done(loop.steps_due(10.05), 0.0)
    assert loop.steps_due(3.0) == 0 and loop.clock_jumps == 1
    assert loop.steps_due(3.01) == 10


def test_fast_loop_runs_one_publish_period_per_tick_and_reports_its_factor() -> None:
    wall = [0.0]
    loop = TickLoop(1000.0, 100.0, real_time=False, wall=lambda: wall[0], cpu=lambda: 0.0)
    for _ in range(10):
        steps = loop.steps_due(0.0)
        wall[0] += 0.05                  # each tick takes 50 ms of wall time
        loop.done(steps, 0.01)
    stats = loop.stats()
    assert stats.sim_time == pytest.approx(0.1) and stats.real_time_factor == pytest.approx(0.2)
    level, message, _ = loop_health(stats, real_time=False)
    assert level == 0 and 'real-time factor 0.20' in message


def test_joint_vector_reorders_by_name_and_refuses_bad_messages() -> None:
    assert joint_vector(['b', 'a'], [2.0, 1.0], ['a', 'b'], 'cmd') == [1.0, 2.0]
    with pytest.raises(CommandError, match=r'cmd: names no joint \(2 values\)'):
        joint_vector([], [1.0, 2.0], ['a', 'b'], 'cmd')  # the bus node refuses it too
    with pytest.raises(CommandError, match=r"cmd: unknown joint\(s\) \['c'\]"):
        joint_vector(['a', 'c'], [1.0, 2.0], ['a', 'b'], 'cmd')
    with pytest.raises(CommandError, match='cmd: 2 names but 1 values'):
        joint_vector(['a', 'b'], [1.0], ['a', 'b'], 'cmd')
    with pytest.raises(CommandError, match='non-finite'):
        joint_vector(['a', 'b'], [1.0, math.nan], ['a', 'b'], 'cmd')


@pytest.mark.parametrize(('values', 'match'), [
    ({'surface': 'ice'}, "unknown surface 'ice'"),
    ({'surface': -0.2}, 'surface mu -0.2'),
    ({'mode': 'ghost'}, "mode 'ghost' must be one of: sim, shadow, twin"),
    ({'scene': 'missing.yaml'}, "scene file 'missing.yaml'"),
    ({'joint_names': ['a', 'a', 'b', 'c', 'd']}, 'must be unique'),
    ({'joint_names': ['a', 'b']}, 'joint_names has 2 values for 5 joints'),
    ({'sensor.max_range': 0.01}, 'min_range'),
    ({'publish_rate': 0.0}, 'publish_rate 0.0 Hz'),
])
def test_bad_parameters_are_refused_naming_the_value(values: dict[str, Any], match: str) -> None:
    with pytest.raises(SimConfigError, match=match):
        config_from(values)


def test_surface_accepts_a_number_as_text_and_scene_inline_yaml() -> None:
    config = config_from({'surface': '0.35', 'scene': '{walls: [{x: 0.5}]}'})
    assert config.surface == 0.35 and config.scene.obstacles[0].name == 'wall_0'


def test_real_time_factor_is_taken_between_ticks_so_the_read_phase_does_not_enter() -> None:
    loop = TickLoop(500.0, 100.0, window=1.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    now = 100.0
    for k in range(201):                      # ticks every 10 ms, 2 ms late at random
        t = now + 0.01 * k + (0.002 if k % 7 == 3 else 0.0)
        loop.done(loop.steps_due(t), 0.001)
        if k == 100:
            first = loop.stats(t + 0.0075)    # read 7.5 ms after the tick
    second = loop.stats(t + 0.0031)
    assert first.real_time_factor == pytest.approx(1.0, abs=0.003)
    assert second.real_time_factor == pytest.approx(1.0, abs=0.003)


def test_a_window_with_dropped_time_or_no_tick_has_a_real_time_factor_below_one() -> None:
    loop = TickLoop(500.0, 100.0, max_catch_up=0.1, window=1.0, wall=lambda: 0.0,
                    cpu=lambda: 0.0)
    loop.done(loop.steps_due(0.0), 0.0)
    loop.done(loop.steps_due(0.5), 0.4)       # two stalls of 0.5 s: 0.4 s dropped in each
    loop.done(loop.steps_due(1.0), 0.0)
    stats = loop.stats(1.0)
    assert stats.dropped == pytest.approx(0.8) and stats.real_time_factor == pytest.approx(0.2)
    assert loop.stats(2.0).real_time_factor == 0.0        # no tick at all in this window
