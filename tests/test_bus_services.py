"""The bus node's servo services and motor mode, against the virtual LX-16A bus, as processes."""

from __future__ import annotations

import math
from pathlib import Path
import re
from typing import Any

from tests.support import collect, executable, Proc, ProcessGroup, wait_record
from worm_description.robot import default_robot, RAD_PER_UNIT, ServoSpec


NODES = Path(__file__).parent / 'nodes'
PROBE = NODES / 'bus_probe.py'
EMULATOR = NODES / 'bus_emulator.py'
PUB = NODES / 'control_pub.py'
VIRTUAL_BUS = executable('virtual_bus')
HOMES = [j.home_units for j in default_robot().joints]
MAX_SPEED = ServoSpec().max_speed

#: A service client on the test's runtime: ``srv_client.py FIFO``; each line written to the FIFO
#: (``SetBool NAME true|false`` or ``Trigger NAME``, NAME fully qualified) is one call, answered
#: by one JSON line.
CLIENT = '''
import json, os, sys
from worm_common import messages, ros

ros.init(args=[])
fifo = sys.argv[1]
os.mkfifo(fifo)
if ros.BACKEND == 'rclpy':
    import rclpy
    node = rclpy.create_node('srv_client', start_parameter_services=False)
else:
    from worm_dds.context import get_default_context
    from worm_dds.service import Client
clients = {}
print('client ready', flush=True)
while True:
    with open(fifo, encoding='utf-8') as lines:
        for line in lines:
            kind, name, *data = line.split()
            srv = messages.get(f'std_srvs/srv/{kind}')
            fields = {'data': data[0] == 'true'} if data else {}
            if ros.BACKEND == 'rclpy':
                client = clients.get(name) or clients.setdefault(
                    name, node.create_client(srv, name))
                client.wait_for_service(timeout_sec=20.0)
                future = client.call_async(srv.Request(**fields))
                rclpy.spin_until_future_complete(node, future, timeout_sec=20.0)
                reply = future.result()
            else:
                client = clients.get(name) or clients.setdefault(
                    name, Client(get_default_context(), f'std_srvs/srv/{kind}', name))
                client.wait_for_service(20.0)
                reply = client.call(20.0, **fields)
            print(json.dumps({'topic': 'reply', 'service': name, 'success': bool(reply.success),
                              'message': reply.message}), flush=True)
'''


class ServiceClient:
    """Calls services from a process on the test's runtime, one FIFO line a call."""

    def __init__(self, procs: ProcessGroup, tmp_path: Path) -> None:
        script = tmp_path / 'srv_client.py'
        script.write_text(CLIENT, encoding='utf-8')
        self.fifo = tmp_path / 'srv_client.fifo'
        self.proc = procs.python('srv_client', script, str(self.fifo))
        self.proc.wait_for('client ready')

    def call(self, kind: str, name: str, *data: str) -> dict[str, Any]:
        start = len(self.proc.lines)
        with open(self.fifo, 'w', encoding='utf-8') as fifo:
            fifo.write(' '.join((kind, name, *data)) + '\n')
        return wait_record(self.proc, 'reply', lambda r: r['service'] == name, after=start,
                           timeout=40.0)


def start_bus(procs: ProcessGroup, link: str, *params: str) -> Proc:
    args = ['run', 'worm_driver', 'bus', '--ros-args', '-p', f'port:={link}']
    for param in params:
        args += ['-p', param]
    return procs.worm('bus', *args)


def start_virtual_bus(procs: ProcessGroup, tmp_path: Path, *args: str) -> str:
    link = str(tmp_path / 'ttyV0')
    emu = procs.start('virtual_bus', [VIRTUAL_BUS, '--link', link, *args])
    emu.wait_for(re.escape(link))
    return link


def command(procs: ProcessGroup, name: str, position: list[float], count: int = 10) -> Proc:
    return procs.python(name, PUB, '--ros-args', '-r', f'__node:={name}', '-p',
                        'topic:=joint_commands', '-p',
                        f'position:=[{", ".join(repr(float(v)) for v in position)}]',
                        '-p', f'count:={count}')


def emulator_loaded(emu: Proc, control: Path) -> dict[int, bool]:
    start = len(emu.lines)
    with open(control, 'w', encoding='utf-8') as fifo:
        fifo.write('state\n')
    rec = collect(emu, 'state', 1, after=start, timeout=5.0)[0][0]
    return {int(k): bool(v['loaded']) for k, v in rec['state'].items()}


def param(procs: ProcessGroup, name: str, *args: str) -> Proc:
    proc = procs.worm(name, 'param', *args, '--timeout', '20')
    proc.wait(40.0)
    return proc


def joint(rec: dict[str, Any], name: str) -> float:
    """The position of joint ``name`` in a joint_states record (NaN if it is not there)."""
    names = rec['name']
    return float(rec['position'][names.index(name)]) if name in names else math.nan


def test_enable_torque_unloads_and_loads_every_servo(procs: ProcessGroup,
                                                     tmp_path: Path) -> None:
    link, control = str(tmp_path / 'ttyV0'), tmp_path / 'control'
    emu = procs.python('emulator', EMULATOR, link, str(control))
    emu.wait_for(re.escape(link))
    bus = start_bus(procs, link, 'telemetry_rate:=10.0')
    probe = procs.python('probe', PROBE)
    client = ServiceClient(procs, tmp_path)
    command(procs, 'first', [0.1, 0.1, 0.1, 0.1, 0.1])
    _, line = collect(probe, 'servo_states', 1, lambda r: all(s['loaded'] for s in r['servos']))
    assert all(emulator_loaded(emu, control).values())     # the first moves loaded them
    reply = client.call('SetBool', '/enable_torque', 'false')
    assert reply == {'topic': 'reply', 'service': '/enable_torque', 'success': True,
                     'message': 'torque off: every servo unloaded; joint commands refused until '
                                'torque on'}
    _, line = collect(probe, 'servo_states', 1,
                      lambda r: not any(s['loaded'] for s in r['servos']), after=line)
    assert not any(emulator_loaded(emu, control).values())
    diag = collect(probe, '/diagnostics', 1, lambda r: 'bus' in r['status'], after=line)[0][0]
    assert diag['status']['bus']['message'].startswith('torque off (enable_torque false)')
    refused = command(procs, 'refused', [0.2] * 5, count=3)
    refused.wait_for('sent 3')
    bus.wait_for(r'WARN.*refused a joint_commands message: torque is off \(enable_torque '
                 r'false\): joint command not sent')
    assert not any(emulator_loaded(emu, control).values())
    reply = client.call('SetBool', '/enable_torque', 'true')
    assert (reply['success'], reply['message']) == (
        True, 'torque on: every servo loaded, holding where it is')
    collect(probe, 'servo_states', 1, lambda r: all(s['loaded'] for s in r['servos']),
            after=line)
    assert all(emulator_loaded(emu, control).values())
    # A servo unloaded for safety (a low supply) refuses torque on, naming it.
    with open(control, 'w', encoding='utf-8') as fifo:
        fifo.write('supply 3 5500\n')
    bus.wait_for(r'ERROR.*bus: servo 3 \(joint_3\) unloaded: temperature', timeout=20.0)
    reply = client.call('SetBool', '/enable_torque', 'true')
    assert not reply['success']
    assert re.fullmatch(r'unloaded for safety, torque not enabled: servo 3 \(joint_3\): '
                        r'temperature \d+ °C, voltage 5.\d\d V', reply['message']), reply
    bus.wait_for(r'WARN.*enable_torque True: unloaded for safety')


def test_motor_speeds_turn_a_joint_until_the_motor_timeout_stops_it(
        procs: ProcessGroup, tmp_path: Path) -> None:
    link = start_virtual_bus(procs, tmp_path)
    bus = start_bus(procs, link, 'motor_timeout:=1.5', 'telemetry_rate:=10.0')
    probe = procs.python('probe', PROBE)
    command(procs, 'first', [0.0] * 5, count=5)
    _, line = collect(probe, 'joint_states', 1, lambda r: len(r['name']) == 5)
    refusals = [
        ('[0.0, 0.0, 9.0, 0.0, 0.0]', 'motor_speeds: joint_3 = 9.0 rad/s is outside '
                                      rf'±{MAX_SPEED:g} rad/s \(motor_speed_max\)'),
        ('[0.0, 0.0, .nan, 0.0, 0.0]', 'motor_speeds: joint_3 = nan rad/s is outside'),
        ('[1.0, 0.0]', r'motor_speeds has 2 values for 5 joints \(joint_1, joint_2, joint_3, '
                       r'joint_4, joint_5\): \[1.0, 0.0\]'),
    ]
    for i, (value, reason) in enumerate(refusals):
        refused = param(procs, f'bad{i}', 'set', '/bus', 'motor_speeds', value)
        assert re.search(f'Setting parameter failed: {reason}', refused.output), refused.output
    ok = param(procs, 'motor', 'set', '/bus', 'motor_speeds', '[0.0, 0.0, 2.0, 0.0, 0.0]')
    assert 'Set parameter successful' in ok.output, ok.output
    bus.wait_for(r'INFO.*motor mode: joint_3 \+2.000 rad/s \(speed -?\d+\)')
    moving, line = collect(probe, 'servo_states', 1,
                           lambda r: [s['mode'] for s in r['servos']] == [0, 0, 1, 0, 0],
                           after=line)
    turns, _ = collect(probe, 'joint_states', 10, lambda r: 'joint_3' in r['name'], after=line)
    angles = [joint(r, 'joint_3') for r in turns]
    assert angles[-1] - angles[0] > 0.05, angles        # turning, angle increasing
    # Not set again within motor_timeout: stopped, and the parameter says so.
    bus.wait_for(r'WARN.*motor_speeds not set again within motor_timeout 1.5 s: stopped '
                 r'joint_3')
    collect(probe, 'servo_states', 1, lambda r: all(s['mode'] == 0 for s in r['servos']),
            after=line)
    bus.wait_for(r'INFO.*motor mode off: every joint in position mode')
    zeros = param(procs, 'get', 'get', '/bus', 'motor_speeds')
    assert re.search(r'Double values are: \[0\.0, 0\.0, 0\.0, 0\.0, 0\.0\]',
                     zeros.output), zeros.output
    # Torque off refuses motor speeds.
    client = ServiceClient(procs, tmp_path)
    assert client.call('SetBool', '/enable_torque', 'false')['success']
    refused = param(procs, 'off', 'set', '/bus', 'motor_speeds', '[0.0, 0.0, 1.0, 0.0, 0.0]')
    assert ('Setting parameter failed: torque is off (enable_torque false): motor speeds not '
            'applied') in refused.output, refused.output


def test_set_home_makes_the_present_position_the_joints_zero(procs: ProcessGroup,
                                                             tmp_path: Path) -> None:
    link = start_virtual_bus(procs, tmp_path, '--fault', 'missing=5')
    bus = start_bus(procs, link)
    probe = procs.python('probe', PROBE)
    client = ServiceClient(procs, tmp_path)
    move = command(procs, 'move', [0.0, 0.2, 0.0, 0.0, 0.0], count=0)  # servo 5 is missing
    _, line = collect(probe, 'joint_states', 1,
                      lambda r: abs(joint(r, 'joint_2') - 0.2) < 0.003)
    busy = client.call('Trigger', '/set_home/joint_2')   # the next command would move it
    assert not busy['success']
    assert re.fullmatch(r'joint commands are arriving \(the last \d\.\d\d s ago\): stop them '
                        r'first, as the next one would move joint_2 by the change; home not '
                        r'changed', busy['message']), busy
    move.stop()
    bus.wait_for(r'WARN.*bus: no joint command for .* s \(> 0.5 s\): hold')
    reply = client.call('Trigger', '/set_home/joint_2')
    assert reply['success'], reply
    match = re.fullmatch(r'joint_2: home (\d+) -> (\d+) units \(its position now reads 0 rad\)',
                         reply['message'])
    assert match and int(match.group(1)) == HOMES[1], reply['message']
    new_home = int(match.group(2))
    assert abs(new_home - HOMES[1]) == round(0.2 / RAD_PER_UNIT)   # 48 units
    collect(probe, 'joint_states', 3, after=line,
            where=lambda r: abs(joint(r, 'joint_2')) < 0.003)
    homes = param(procs, 'homes', 'get', '/bus', 'homes')
    assert str(new_home) in homes.output, homes.output
    missing = client.call('Trigger', '/set_home/joint_5')
    assert not missing['success']
    assert re.fullmatch(r'servo 5 \(joint_5\) did not answer \(.+\): home not changed',
                        missing['message']), missing['message']
    assert param(procs, 'homes2', 'get', '/bus', 'homes').output == homes.output

