"""The bus node as a process against the virtual LX-16A bus (virtual_bus or a test emulator)."""

from __future__ import annotations

import math
from pathlib import Path
import re
import signal
import time
from typing import Any

import pytest
import yaml

from tests.support import collect, executable, json_records, Proc, ProcessGroup
from worm_description.robot import default_robot
from worm_driver.bus_params import PARAMETERS
from worm_driver.mapping import JointMapping


ROOT = Path(__file__).resolve().parent.parent
NODES = Path(__file__).parent / 'nodes'
PROBE = NODES / 'bus_probe.py'
EMULATOR = NODES / 'bus_emulator.py'
PARAM_CHECK = NODES / 'param_check.py'
PUB = NODES / 'control_pub.py'
VIRTUAL_BUS = executable('virtual_bus')
NAMES = list(default_robot().joint_names)
TARGET = [0.3, -0.2, 0.1, 0.25, -0.3]
#: Half a servo unit (0.24°) plus a little: a read-back target is this close.
TOLERANCE = 0.0025


def _floats(values: Any) -> str:
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


def start_virtual_bus(procs: ProcessGroup, tmp_path: Path, *args: str) -> tuple[Proc, str]:
    """``virtual_bus`` with a trailing ``--ros-args`` as launch_ros appends it; the link."""
    link = str(tmp_path / 'ttyV0')
    emu = procs.start('virtual_bus', [VIRTUAL_BUS, '--link', link, *args,
                                      '--ros-args', '-r', '__node:=emulator'])
    emu.wait_for(re.escape(link))
    return emu, link


def start_emulator(procs: ProcessGroup, tmp_path: Path) -> tuple[Proc, str, Path]:
    """The test emulator (state and supply control through a FIFO); link and FIFO."""
    link, control = str(tmp_path / 'ttyV0'), tmp_path / 'control'
    emu = procs.python('emulator', EMULATOR, link, str(control))
    emu.wait_for(re.escape(link))
    return emu, link, control


def emulator_state(emu: Proc, control: Path) -> dict[int, dict[str, Any]]:
    """Ask the test emulator for its servos' state."""
    start = len(emu.lines)
    with open(control, 'w', encoding='utf-8') as fifo:
        fifo.write('state\n')
    rec = collect(emu, 'state', 1, after=start, timeout=5.0)[0][0]
    return {int(k): v for k, v in rec['state'].items()}


def start_bus(procs: ProcessGroup, link: str, *params: str) -> Proc:
    args = ['run', 'worm_driver', 'bus', '--ros-args', '-p', f'port:={link}']
    for param in params:
        args += ['-p', param]
    return procs.worm('bus', *args)


def start_pub(procs: ProcessGroup, name: str, position: Any, *params: str) -> Proc:
    args = ['--ros-args', '-r', f'__node:={name}', '-p', 'topic:=joint_commands',
            '-p', f'position:={_floats(position)}']
    for param in params:
        args += ['-p', param]
    return procs.python(name, PUB, *args)




def at_target(rec: dict[str, Any], target: list[float] = TARGET) -> bool:
    return rec['name'] == NAMES and all(
        abs(p - t) < TOLERANCE for p, t in zip(rec['position'], target, strict=True))


def servo(rec: dict[str, Any], sid: int) -> dict[str, Any]:
    return next(s for s in rec['servos'] if s['id'] == sid)


def test_commands_move_the_servos_and_the_watchdog_unloads_when_they_stop(
        procs: ProcessGroup, tmp_path: Path) -> None:
    _, link = start_virtual_bus(procs, tmp_path)
    bus = start_bus(procs, link, 'on_timeout:=unload', 'watchdog_timeout:=0.3')
    probe = procs.python('probe', PROBE)
    collect(probe, 'joint_states', 1, lambda r: r['name'] == NAMES)
    pub = start_pub(procs, 'commands', TARGET, 'count:=60')
    reached, line = collect(probe, 'joint_states', 10, at_target)
    stamps = [r['stamp'] for r in reached]
    assert stamps == sorted(stamps) and all(len(r['velocity']) == 5 for r in reached)
    mapping = JointMapping.from_robot()
    states, line = collect(probe, 'servo_states', 1,
                           lambda r: all(s['loaded'] for s in r['servos']), after=line)
    for s in states[0]['servos']:
        assert s['position_units'] == mapping.to_units(s['joint'], TARGET[s['id'] - 1])
        assert (s['mode'], s['responding'], s['fault']) == (0, True, '')
        assert 7.25 < s['voltage'] < 7.45 and s['temperature'] >= 25  # 7.4 V, 0.1 V drop moving
    diag, _ = collect(probe, '/diagnostics', 1, after=line)
    rate = float(diag[0]['status']['bus']['values']['read_rate_hz'])
    print(f'\nmeasured read rate (joint_states): {rate:.1f} Hz (read_rate 50)')
    assert rate > 30.0
    pub.wait_for('sent 60')
    diag, line = collect(probe, '/diagnostics', 1,
                         lambda r: r['status']['bus']['values']['state'] == 'watchdog',
                         after=line)
    assert diag[0]['status']['bus']['level'] == 1
    assert diag[0]['status']['bus']['message'].endswith('unload applied')
    bus.wait_for(r'WARN.*no joint command for .* s \(> 0.3 s\): unload')
    collect(probe, 'servo_states', 1, lambda r: not any(s['loaded'] for s in r['servos']),
            after=line)


def test_unplug_and_replug_resumes_joint_states_within_one_second(
        procs: ProcessGroup, tmp_path: Path) -> None:
    emu, link = start_virtual_bus(procs, tmp_path)
    bus = start_bus(procs, link)
    probe = procs.python('probe', PROBE)
    collect(probe, 'joint_states', 1, lambda r: r['name'] == NAMES)
    emu.signal(signal.SIGUSR1)
    bus.wait_for(r'ERROR.*bus: port lost .*; reconnecting')
    _, line = collect(probe, '/diagnostics', 1, lambda r: r['status']['bus']['level'] == 2)
    time.sleep(0.8)  # the scenario: the adapter stays unplugged (backoff reaches its maximum)
    assert bus.popen.poll() is None
    start = len(probe.lines)
    replugged = time.monotonic()
    emu.signal(signal.SIGUSR2)
    first, _ = collect(probe, 'joint_states', 1,
                       lambda r: r['name'] == NAMES and r['t'] > replugged, after=start)
    recovery = first[0]['t'] - replugged
    print(f'\nreplug -> first complete joint_states: {recovery:.3f} s')
    assert recovery < 1.0
    bus.wait_for(r'bus: connected to .*ttyV0', timeout=1.0)
    diag, _ = collect(probe, '/diagnostics', 1, lambda r: r['status']['bus']['level'] == 0,
                      after=start)
    assert diag[0]['status']['bus']['values']['reconnects'] == '1'


def test_missing_servo_is_reported_while_the_others_keep_publishing(
        procs: ProcessGroup, tmp_path: Path) -> None:
    _, link = start_virtual_bus(procs, tmp_path, '--fault', 'missing=3')
    bus = start_bus(procs, link, 'telemetry_rate:=5.0')
    probe = procs.python('probe', PROBE)
    others = [n for n in NAMES if n != 'joint_3']
    diag, line = collect(probe, '/diagnostics', 1, lambda r: r['status']['bus']['level'] == 0
                         and r['status']['bus: servo 3 (joint_3)']['level'] == 2)
    status = diag[0]['status']
    assert 'not answering' in status['bus: servo 3 (joint_3)']['message']
    assert status['bus: servo 3 (joint_3)']['hardware_id'] == f'{link}/3'
    assert status['bus']['hardware_id'] == link
    for sid in (1, 2, 4, 5):
        assert status[f'bus: servo {sid} (joint_{sid})']['level'] == 0
    collect(probe, 'joint_states', 20, lambda r: r['name'] == others, after=line)
    diag, _ = collect(probe, '/diagnostics', 1, after=line)
    rate = float(diag[0]['status']['bus']['values']['read_rate_hz'])
    print(f'\nread rate with servo 3 missing: {rate:.1f} Hz (read_rate 50)')
    assert rate > 25.0
    states, _ = collect(probe, 'servo_states', 1, after=line)
    missing = servo(states[0], 3)
    assert not missing['responding'] and missing['timeouts'] > 0
    assert 'not answering' in missing['fault']
    assert all(servo(states[0], i)['responding'] for i in (1, 2, 4, 5))
    bus.wait_for(r'ERROR.*bus: servo 3 \(joint_3\) stopped answering')


def test_low_supply_unloads_that_servo_with_an_error_and_it_recovers(
        procs: ProcessGroup, tmp_path: Path) -> None:
    emu, link, control = start_emulator(procs, tmp_path)
    bus = start_bus(procs, link, 'telemetry_rate:=10.0')
    probe = procs.python('probe', PROBE)
    start_pub(procs, 'commands', TARGET)
    _, line = collect(probe, 'servo_states', 1, lambda r: all(s['loaded'] for s in r['servos']))
    with open(control, 'w', encoding='utf-8') as fifo:
        fifo.write('supply 2 5500\n')
    name = 'bus: servo 2 (joint_2)'
    diag, _ = collect(probe, '/diagnostics', 1, lambda r: r['status'][name]['level'] == 2,
                      after=line)
    assert re.search(r'voltage 5\.[45]0 V outside \[6\.00, 8\.40\] V',
                     diag[0]['status'][name]['message'])
    assert 'unloaded for safety' in diag[0]['status'][name]['message']
    bus.wait_for(r'ERROR.*bus: servo 2 \(joint_2\) unloaded: temperature .* voltage 5\.[45]0 V')
    states, line = collect(probe, 'servo_states', 1, lambda r: not servo(r, 2)['loaded'],
                           after=line)
    assert 'unloaded for safety' in servo(states[0], 2)['fault']
    assert all(servo(states[0], i)['loaded'] for i in (1, 3, 4, 5))
    state = emulator_state(emu, control)
    assert [state[i]['loaded'] for i in (1, 2, 3, 4, 5)] == [True, False, True, True, True]
    with open(control, 'w', encoding='utf-8') as fifo:
        fifo.write('supply 2 7400\n')
    bus.wait_for(r'bus: servo 2 \(joint_2\) back in range')
    collect(probe, 'servo_states', 1, lambda r: servo(r, 2)['loaded'] and not servo(r, 2)['fault'],
            after=line)


def test_bad_joint_commands_are_refused_and_the_node_keeps_driving(
        procs: ProcessGroup, tmp_path: Path) -> None:
    _, link = start_virtual_bus(procs, tmp_path)
    bus = start_bus(procs, link)
    probe = procs.python('probe', PROBE)
    start_pub(procs, 'commands', TARGET)
    start_pub(procs, 'bad', [1.0] * 5, 'bad:=[nan_position, unknown_name, short_position]')
    start_pub(procs, 'beyond', [2.0] * 5, 'rate:=10.0')
    for reason in (r'joint_2: position nan is not a finite number',
                   r"unknown joint 'joint_9'; known: joint_1, joint_2",
                   r'5 joint names but 4 positions', r'position 2\.0000 rad is outside'):
        bus.wait_for(rf'WARN.*refused a joint_commands message: .*{reason}')
    _, line = collect(probe, 'joint_states', 1, at_target)
    states, line = collect(probe, 'joint_states', 25, after=line)
    assert all(at_target(r) for r in states)
    diag, _ = collect(probe, '/diagnostics', 1, after=line)
    assert int(diag[0]['status']['bus']['values']['refused_commands']) > 10
    assert bus.popen.poll() is None
    # Repeats are logged one per 2 s (docs/driver.md), the first of each reason at once.
    bus.wait_for(r'refused so far')
    repeated = 0
    for _, text in bus.follow(timeout=10.0):     # woken by each new line of the bus node
        repeated += 'refused so far' in text
        if repeated >= 3:
            break
    refusals = [(float(m.group(1)), 'refused so far' in x) for x in bus.lines
                if (m := re.search(r'\[(\d+\.\d+)\].*refused a joint_commands message', x))]
    repeats = [t for t, repeat in refusals if repeat]
    assert len(repeats) >= 3, bus.output()
    gaps = [b[0] - a[0] for a, b in zip(refusals, refusals[1:], strict=False) if b[1]]
    print(f'\nrefusal log: {len(refusals)} lines, gaps before repeats {gaps}')
    assert min(gaps) > 1.9


@pytest.mark.parametrize(('sig', 'action', 'loaded'), [
    (signal.SIGINT, 'unload', False), (signal.SIGTERM, 'hold', True)])
def test_shutdown_applies_on_shutdown_and_exits_zero(procs: ProcessGroup, tmp_path: Path,
                                                     sig: int, action: str,
                                                     loaded: bool) -> None:
    emu, link, control = start_emulator(procs, tmp_path)
    bus = start_bus(procs, link, f'on_shutdown:={action}', 'watchdog_timeout:=5.0')
    probe = procs.python('probe', PROBE)
    start_pub(procs, 'commands', TARGET)
    collect(probe, 'joint_states', 1, at_target)
    assert all(s['loaded'] for s in emulator_state(emu, control).values())
    bus.signal(sig)
    assert bus.wait(timeout=10) == 0
    assert f'bus shut down: on_shutdown {action} sent to every servo' in bus.output
    assert [s['loaded'] for s in emulator_state(emu, control).values()] == [loaded] * 5


def test_runtime_updates_of_read_only_or_invalid_parameters_are_refused(
        procs: ProcessGroup, tmp_path: Path) -> None:
    check = procs.python('check', PARAM_CHECK, 'worm_driver.bus_node:BusNode',
                         'port="/dev/ttyUSB1"', 'watchdog_timeout=-1.0',
                         'on_timeout="drop"', 'move_time_min_ms=2000', 'watchdog_timeout=1.5',
                         'on_shutdown="unload"', '--ros-args', '-p',
                         f'port:={tmp_path / "absent"}')
    assert check.wait(timeout=20) == 0, check.output
    results = [r for _, r in json_records(check)]
    assert [r['successful'] for r in results] == [False, False, False, False, True, True]
    assert 'port' in results[0]['reason'] and results[0]['value'].endswith('absent')
    assert 'watchdog_timeout = -1.0 is out of range' in results[1]['reason']
    assert "on_timeout 'drop' must be one of hold|unload" in results[2]['reason']
    assert 'move_time_min_ms = 2000 is out of range' in results[3]['reason']
    assert (results[4]['value'], results[4]['config']) == (1.5, 1.5)
    assert (results[5]['value'], results[5]['config']) == ('unload', 'unload')


def test_params_file_lists_every_parameter_with_its_default() -> None:
    text = (ROOT / 'src/worm_driver/config/bus.yaml').read_text(encoding='utf-8')
    params = yaml.safe_load(text)['/**/bus']['ros__parameters']
    assert list(params) == [p.name for p in PARAMETERS]
    for p in PARAMETERS:
        value = params[p.name]
        if isinstance(p.default, float):
            assert isinstance(value, float) and value == p.default, p.name
        elif isinstance(p.default, list) and p.default and isinstance(p.default[0], float):
            assert all(math.isclose(v, d) for v, d in zip(value, p.default, strict=True)), p.name
        else:
            assert value == p.default, p.name


def test_virtual_bus_ignores_ros_args_and_stops_cleanly_on_sigint(
        procs: ProcessGroup, tmp_path: Path) -> None:
    emu, link = start_virtual_bus(procs, tmp_path, '--ids', '1,2')
    assert Path(link).is_symlink()
    emu.signal(signal.SIGINT)
    assert emu.wait(timeout=10) == 0
    assert not Path(link).exists()
    bad = procs.start('bad', [VIRTUAL_BUS, '--link', link, '--fault', 'bogus=1'])
    assert bad.wait(timeout=10) == 2
    assert "virtual_bus: error: unknown fault 'bogus'" in bad.output


def test_a_live_port_change_moves_the_node_to_the_new_bus(
        procs: ProcessGroup, tmp_path: Path) -> None:
    (tmp_path / 'a').mkdir()
    (tmp_path / 'b').mkdir()
    old_emu, old_link = start_virtual_bus(procs, tmp_path / 'a')
    _, new_link = start_virtual_bus(procs, tmp_path / 'b')
    bus = start_bus(procs, old_link)
    probe = procs.python('probe', PROBE)
    collect(probe, 'joint_states', 1, lambda r: r['name'] == NAMES)
    switch = procs.worm('switch', 'param', 'set', '/bus', 'port', new_link)
    assert switch.wait(timeout=20) == 0, switch.output
    bus.wait_for(rf'bus: switched from .*{re.escape(old_link)} to .*{re.escape(new_link)}')
    old_emu.signal(signal.SIGUSR1)  # unplug the old bus: the node must not notice
    start = len(probe.lines)
    after = time.monotonic()
    collect(probe, 'joint_states', 5, lambda r: r['name'] == NAMES and r['t'] > after,
            after=start)
    collect(probe, '/diagnostics', 1, lambda r: r['status']['bus']['level'] == 0
            and r['status']['bus']['values']['port'] == new_link, after=start)
    assert 'port lost' not in bus.output
