"""
The whole system under faults: a killed bus node, an unplugged adapter, an obstacle, bad input.

Real processes in their own ROS domain: the emulated scenario (virtual LX-16A bus, bus node, twin,
planner, controller) or the sim scenario, watched and driven through the real topics by
tests/nodes/system_probe.py (JSON lines out, orders in through a FIFO).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
import re
import signal
import time

import pytest

from tests.support import ProcessGroup
from tests.system_support import (
    assert_alive,
    diag,
    emulated_commands,
    HALTED,
    IDLE,
    launch,
    NAMES,
    pid_of,
    RUNNING,
    START,
)


def test_killed_bus_node_makes_the_controller_stale_and_a_restart_recovers(
        procs: ProcessGroup, tmp_path: Path, probe_factory) -> None:
    plan = emulated_commands(tmp_path)
    assert set(plan) == {'virtual_bus', 'bus', 'twin', 'planner', 'controller'}
    procs.start('virtual_bus', plan['virtual_bus']).wait_for(re.escape(str(tmp_path / 'ttyV0')))
    bus = procs.start('bus', plan['bus'])
    others = [procs.start(name, plan[name]) for name in ('twin', 'planner', 'controller')]
    probe = probe_factory('joint_states', 'twin/joint_states', 'controller/state',
                          'gait/status', '/diagnostics')
    probe.wait('controller/state', lambda r: not r['stale'], timeout=30)
    probe.gait(step_length=0.02, phase_time=1.0, cycles=0)
    probe.wait('gait/status', lambda r: r['state'] == RUNNING and r['phase'] == 'A->B')

    bus.popen.kill()                        # SIGKILL mid-gait: no shutdown hook runs
    killed = time.monotonic()
    assert bus.wait(timeout=10) == -signal.SIGKILL
    stale = probe.wait('controller/state', lambda r: r['stale'] and r['t'] > killed)
    print(f'\nbus killed -> controller/state stale: {stale["t"] - killed:.3f} s '
          '(stale_timeout 0.5 s)')
    assert stale['t'] - killed < 1.5
    warn = probe.wait('/diagnostics', diag('controller: joint control',
                                           lambda r: r['level'] == 1 and r['t'] > stale['t']))
    assert 'holding the last command' in warn['message'], warn['message']
    # The twin keeps running on the held command: a second of its joint states, and the gait.
    probe.wait('twin/joint_states', lambda r: r['t'] > stale['t'] + 1.0, after=stale['line'])
    twin_states = list(probe.records('twin/joint_states', stale['line']))
    # The twin publishes at 50 Hz (its publish_rate): at least 90 % of that in the second.
    assert len(twin_states) >= 45, len(twin_states)
    assert not list(probe.records('joint_states', stale['line'] + 1))
    assert all(p.popen.poll() is None for p in others)

    restarted = time.monotonic()
    again = procs.start('bus (restarted)', plan['bus'])
    first = probe.wait('joint_states', lambda r: r['t'] > restarted and r['name'] == NAMES,
                       timeout=20)
    fresh = probe.wait('controller/state', lambda r: not r['stale'] and r['t'] > first['t'])
    print(f'bus restarted -> joint_states: {first["t"] - restarted:.3f} s, controller fresh: '
          f'{fresh["t"] - restarted:.3f} s')
    probe.wait('/diagnostics', diag('controller: joint control',
                                    lambda r: r['level'] == 0 and r['t'] > fresh['t']))
    again.wait_for(r'bus: connected to .*ttyV0')
    probe.wait('gait/status', lambda r: r['state'] == RUNNING and r['t'] > fresh['t'])
    assert all(p.popen.poll() is None for p in [again, *others])


# --- 2. the adapter unplugged and replugged ---------------------------------------------------

def test_unplugged_adapter_is_reported_and_replug_resumes_joint_states_within_one_second(
        procs: ProcessGroup, tmp_path: Path, probe_factory) -> None:
    system = launch(procs, tmp_path, 'emulated.launch.yaml', f'port:={tmp_path}/ttyV0')
    vbus = pid_of(system, 'virtual_bus')
    probe = probe_factory('joint_states', 'twin/joint_states', 'controller/state',
                          '/diagnostics')
    probe.wait('controller/state', lambda r: not r['stale'], timeout=30)

    os.kill(vbus, signal.SIGUSR1)
    unplugged = time.monotonic()
    system.wait_for(r'\[bus-\d+\].*ERROR.*bus: port lost .*; reconnecting')
    lost = probe.wait('/diagnostics', diag('bus', lambda r: r['level'] == 2
                                           and r['t'] > unplugged))
    print(f'\nunplug -> bus diagnostics ERROR: {lost["t"] - unplugged:.3f} s ({lost["message"]})')
    # The adapter stays out until the controller sees its measurements go stale.
    stale = probe.wait('controller/state', lambda r: r['stale'] and r['t'] > unplugged)
    assert_alive(system)
    probe.flowing(('twin/joint_states',), stale['line'])

    os.kill(vbus, signal.SIGUSR2)
    replugged = time.monotonic()
    first = probe.wait('joint_states', lambda r: r['t'] > replugged and r['name'] == NAMES,
                       after=stale['line'])
    recovery = first['t'] - replugged
    print(f'replug -> first complete joint_states: {recovery:.3f} s')
    assert recovery < 1.0
    # The port's ERROR clears (a busy machine may leave a telemetry WARN: positions come first).
    ok = probe.wait('/diagnostics', diag('bus', lambda r: r['level'] < 2), after=first['line'])
    assert ok['values']['reconnects'] == '1'
    probe.wait('controller/state', lambda r: not r['stale'], after=first['line'])
    assert_alive(system)


# --- 2b. lost and corrupt replies: positions keep their rate, telemetry gives way ------------

def _with_fault(command: list[str], fault: str) -> list[str]:
    """A virtual_bus command line with ``--fault`` (before a trailing ``--ros-args``)."""
    at = command.index('--ros-args') if '--ros-args' in command else len(command)
    return command[:at] + ['--fault', fault] + command[at:]


@pytest.mark.parametrize('fault', ['drop=0.33,seed=3', 'corrupt=0.25,seed=3'])
def test_under_lost_or_corrupt_replies_the_gait_runs_and_the_controller_keeps_control(
        procs: ProcessGroup, tmp_path: Path, probe_factory, fault: str) -> None:
    plan = emulated_commands(tmp_path)
    procs.start('virtual_bus', _with_fault(plan['virtual_bus'], fault)).wait_for(
        re.escape(str(tmp_path / 'ttyV0')))
    for name in ('bus', 'twin', 'planner', 'controller'):
        procs.start(name, plan[name])
    probe = probe_factory('joint_states', 'controller/state', 'gait/status', '/diagnostics')
    probe.wait('controller/state', lambda r: not r['stale'], timeout=30)
    probe.gait(step_length=0.02, phase_time=1.0, cycles=0)
    running = probe.wait('gait/status', lambda r: r['state'] == RUNNING)
    end = probe.wait('joint_states', lambda r: r['t'] > running['t'] + 3.0,
                     after=running['line'])
    states = [r for r in probe.records('joint_states', running['line'])
              if running['t'] < r['t'] <= end['t']]
    rate = len(states) / (end['t'] - running['t'])
    complete = sum(r['name'] == NAMES for r in states) / (end['t'] - running['t'])
    bus = probe.wait('/diagnostics', diag('bus', lambda r: r['t'] > running['t']))
    print(f'\n{fault}: joint_states {rate:.1f}/s ({complete:.1f}/s complete) during the gait; '
          f'bus: {bus["message"]}; reply timeout {bus["values"]["reply_timeout"]} s')
    # The whole system loads this shared 2-core VM (load average 3-5): replies then come late,
    # the reply timeout lengthens and the rate depends on the load (5-22/s measured at 33 %
    # dropped). The 60 % floor is asserted on the bus node alone (tests/test_bus_node.py) and
    # by bench/bus_faults.py; here the controller must stay (nearly) fresh and the gait run.
    assert rate > 2.0
    states = [r for r in probe.records('controller/state', running['line']) if r['t'] <= end['t']]
    stale = sum(r['stale'] for r in states)
    print(f'controller/state stale in {stale} of {len(states)} messages')
    assert stale <= 0.2 * len(states)  # a slow spell may make it stale briefly, never for long
    assert 'transactions failed' in bus['message']
    probe.wait('gait/status', lambda r: r['state'] == RUNNING and r['t'] > end['t'])
    probe.wait('controller/state', lambda r: not r['stale'], after=end['line'])


# --- 3. an obstacle ahead ---------------------------------------------------------------------

BOX_FACE = 0.22     # m ahead of the head tip (odom x = 0 at the start)
STOP_DISTANCE = 0.18


def test_obstacle_ahead_halts_the_gait_before_the_head_reaches_it(
        procs: ProcessGroup, tmp_path: Path, probe_factory) -> None:
    scene = tmp_path / 'scene.yaml'
    scene.write_text('obstacles:\n  - {name: box, size: [0.04, 0.4, 0.2], '
                     f'position: [{BOX_FACE + 0.02}, 0.0, 0.1]}}\n')
    system = launch(procs, tmp_path, 'sim.launch.yaml', f'scene:={scene}')
    probe = probe_factory('gait/status', 'odom', 'range')
    first = probe.wait('range', lambda r: math.isfinite(r['range']), timeout=30)
    assert first['range'] == pytest.approx(BOX_FACE, abs=0.01)
    probe.gait(step_length=0.02, phase_time=1.0, cycles=20, stop_distance=STOP_DISTANCE)
    running = probe.wait('gait/status', lambda r: r['state'] == RUNNING)
    halted = probe.wait('gait/status', lambda r: r['state'] != RUNNING, after=running['line'],
                        timeout=40)
    assert halted['state'] == HALTED, halted
    m = re.fullmatch(rf'obstacle at ([\d.]+) m < stop distance {STOP_DISTANCE:g} m',
                     halted['reason'])
    assert m, halted['reason']
    assert 1 <= halted['cycle'] < 20
    # Held there: the head stays put for a second after the halt.
    settled = probe.wait('odom', lambda r: r['t'] > halted['t'] + 0.5, after=halted['line'])
    later = probe.wait('odom', lambda r: r['t'] > settled['t'] + 1.0, after=settled['line'])
    assert later['x'] == pytest.approx(settled['x'], abs=0.002)
    head = max(r['x'] for r in probe.records('odom'))
    print(f'\nhalted after {halted["cycle"]} cycles, {halted["reason"]}; head at most '
          f'{head * 100:.1f} cm, box face at {BOX_FACE * 100:.1f} cm')
    assert head < BOX_FACE - 0.5 * STOP_DISTANCE
    # The reading that halted it is the box: range + head position = the box face.
    assert float(m.group(1)) + settled['x'] == pytest.approx(BOX_FACE, abs=0.02)
    assert probe.wait('gait/status', after=later['line'])['state'] == HALTED
    assert_alive(system)


# --- 4. bad input on the real topics ----------------------------------------------------------

BAD_GAIT = [
    ({'step_length': math.nan, 'phase_time': 1.0, 'cycles': 1}, r'nan'),
    ({'step_length': 0.02, 'phase_time': -1.0, 'cycles': 1}, r'-1\.0'),
    ({'action': 9, 'step_length': 0.02, 'phase_time': 1.0}, r'unknown action 9'),
]
BAD_COMMANDS = [
    (NAMES, [0.0, math.nan, 0.0, 0.0, 0.0], r'joint_2: position nan is not a finite number'),
    ([*NAMES[:4], 'joint_9'], [0.0] * 5, r"unknown joint 'joint_9'"),
    (NAMES, [0.0] * 4, r'5 joint names but 4 positions'),
]
FLOWING = ('joint_states', 'twin/joint_states', 'controller/state', 'gait/status')


def test_bad_input_is_refused_and_logged_and_the_system_still_walks(
        procs: ProcessGroup, tmp_path: Path, probe_factory) -> None:
    system = launch(procs, tmp_path, 'emulated.launch.yaml', f'port:={tmp_path}/ttyV0')
    probe = probe_factory('joint_states', 'twin/joint_states', 'controller/state',
                          'gait/status', '/diagnostics')
    probe.wait('controller/state', lambda r: not r['stale'], timeout=30)
    for fields, words in BAD_GAIT:
        start = probe.mark()
        probe.gait(**{'action': START, **fields})
        refused = probe.wait('gait/status', lambda r, w=words: re.search(w, r['reason']),
                             after=start)
        assert refused['state'] == IDLE
        system.wait_for(rf'\[planner-\d+\].*WARN.*gait/command: .* refused: .*{words}')
    for names, position, words in BAD_COMMANDS:
        probe.joints('joint_commands', position, names, subscribers=2)
        system.wait_for(rf'\[bus-\d+\].*WARN.*refused a joint_commands message: .*{words}')
    system.wait_for(r'\[twin-\d+\].*WARN.*refused: joint_commands position')
    twin = probe.wait('/diagnostics', diag('twin: simulation',
                                           lambda r: int(r['values']['refused_messages']) > 0))
    assert twin['level'] == 1, twin
    probe.joints('joint_setpoints', [0.0, 0.0, math.nan, 0.0, 0.0])
    system.wait_for(r'\[controller-\d+\].*WARN.*refused a joint_setpoints message: .*nan')
    refused = probe.wait('/diagnostics', diag('controller: joint control', lambda r: int(
        r['values']['refused setpoints']) > 0))
    after_bad = refused['line']
    probe.flowing(FLOWING, after_bad)
    assert_alive(system)

    probe.gait(step_length=0.02, phase_time=1.0, cycles=1)
    running = probe.wait('gait/status', lambda r: r['state'] == RUNNING and not r['reason'],
                         after=after_bad)
    done = probe.wait('gait/status', lambda r: r['state'] == IDLE and r['cycle'] == 1,
                      after=running['line'], timeout=20)
    moved = max(abs(q) for r in probe.records('joint_states', running['line'])
                if r['t'] < done['t'] for q in r['position'])
    print(f'\nafter the bad input, one cycle ran: largest measured joint angle '
          f'{math.degrees(moved):.1f} deg')
    assert moved > math.radians(20)
    probe.flowing(FLOWING, done['line'])
    assert_alive(system)
    # Nothing refused reached an output: every measurement, setpoint and command is finite.
    for topic, key in (('joint_states', 'position'), ('twin/joint_states', 'position'),
                       ('controller/state', 'desired'), ('controller/state', 'output')):
        assert all(math.isfinite(v) for r in probe.records(topic) for v in r[key]), topic


# --- regressions of product bugs these system tests found ---------------------------------------

def test_empty_joint_commands_are_refused_and_do_not_feed_the_watchdog(
        procs: ProcessGroup, tmp_path: Path, probe_factory) -> None:
    plan = emulated_commands(tmp_path)
    procs.start('virtual_bus', plan['virtual_bus']).wait_for(re.escape(str(tmp_path / 'ttyV0')))
    bus = procs.start('bus', [*plan['bus'], '-p', 'watchdog_timeout:=0.3',
                              '-p', 'on_timeout:=unload'])
    probe = probe_factory('joint_states', '/diagnostics')
    probe.wait('joint_states', timeout=30)
    probe.joints('joint_commands', [0.1] * 5)
    tripped = probe.wait('/diagnostics', diag('bus', lambda r: r['values']['state'] ==
                                              'watchdog'))
    # Each servo's `loaded` comes from its own telemetry read: wait until all five said so.
    for i in range(1, 6):
        probe.wait('/diagnostics', diag(f'bus: servo {i} (joint_{i})',
                                        lambda r: r['values']['loaded'] == 'False'),
                   after=tripped['line'])
    # What `worm topic pub /worm/joint_commands sensor_msgs/msg/JointState` sends by default.
    start = probe.mark()
    procs.worm('empty', 'topic', 'pub', '-r', '10', '/worm/joint_commands',
               'sensor_msgs/msg/JointState', '{}')
    bus.wait_for(r'WARN.*refused a joint_commands message: ', timeout=10)
    refused = time.monotonic()
    probe.wait('/diagnostics', diag('bus', lambda r: r['t'] > refused + 1.0), after=start)
    fed = [r for r in probe.records('/diagnostics', start)
           if (r['name'] == 'bus' and r['values']['state'] != 'watchdog')
           or (r['name'].startswith('bus: servo') and r['values']['loaded'] == 'True')]
    assert not fed, fed[0]


def test_halt_reason_prints_a_distance_below_the_stop_distance() -> None:
    from worm_gait.planner import Action, GaitPlanner, GaitRequest
    planner = GaitPlanner()
    assert planner.command(GaitRequest(Action.START, 0.02, 1.0, 0, 1, STOP_DISTANCE)).accepted
    planner.step(0.1)
    planner.update_range(STOP_DISTANCE - 0.0004)    # as in the obstacle test above
    for _ in range(60):                              # to the end of the phase
        planner.step(0.02)
    assert planner.status().state == HALTED
    m = re.fullmatch(r'obstacle at ([\d.]+) m < stop distance ([\d.]+) m',
                     planner.status().reason)
    assert m and float(m.group(1)) < float(m.group(2)), planner.status().reason
