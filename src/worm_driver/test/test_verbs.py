import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
import yaml

from worm_cli.cli import main
from worm_driver.errors import EmulatorError
from worm_driver.verbs.bus import parse_ids
from worm_driver.virtual import Faults


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_scan_lists_present_ids_and_flags_duplicates(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2, 3), faults=Faults(duplicate={3}))
    rc, out, _ = _run(capsys, 'bus', 'scan', '--port', str(vbus.link), '--ids', '0-5',
                      '--timeout', '0.01', '--retries', '0')
    assert rc == 1
    assert out.splitlines()[:2] == ['1', '2'] and 'NO VALID REPLY' in out.splitlines()[2]


def test_read_json_has_every_register_of_every_servo(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2))
    rc, out, _ = _run(capsys, 'bus', 'read', '--port', str(vbus.link), '--ids', '1,2', '--json')
    data = json.loads(out)
    assert rc == 0 and set(data) == {'1', '2'}
    assert data['2']['position'] == 415 and data['1']['temperature_limit'] == 85
    assert len(data['1']) == 16 and data['1']['errors'] == {}


def test_read_reports_an_unanswered_register_alone_with_its_error(make_vbus, capsys):
    vbus = make_vbus(ids=(1,), faults=Faults(silent={8}))  # no MOVE_TIME_WAIT_READ replies
    rc, out, _ = _run(capsys, 'bus', 'read', '--port', str(vbus.link), '--ids', '1', '--json',
                      '--timeout', '0.01', '--retries', '0')
    regs = json.loads(out)['1']
    assert rc == 1 and regs['preset'] is None
    assert list(regs['errors']) == ['preset']
    assert 'no reply to MOVE_TIME_WAIT_READ' in regs['errors']['preset']
    assert regs['position'] == 498 and regs['temperature_limit'] == 85 and regs['id'] == 1
    rc, out, _ = _run(capsys, 'bus', 'read', '--port', str(vbus.link), '--ids', '1',
                      '--timeout', '0.01', '--retries', '0')
    lines = {line.split()[0]: line for line in out.splitlines()[1:]}
    assert 'error: servo 1: no reply' in lines['preset']
    assert lines['position'].endswith(' 498 units = 119.52° (joint_1 +0.000 rad)')


def test_scan_of_every_id_takes_a_few_seconds_by_default(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2, 3, 4, 5))
    start = time.monotonic()
    rc, out, _ = _run(capsys, 'bus', 'scan', '--port', str(vbus.link))
    took = time.monotonic() - start
    print(f'scan 0-253: {took:.2f} s', file=sys.stderr)
    assert rc == 0 and out.split() == ['1', '2', '3', '4', '5']
    # 249 silent IDs x 12 ms = 3.1 s on a quiet machine; it was 43 s with the read's 50 ms x 3
    assert took < 10.0


def test_scan_with_an_echoing_adapter_and_echo_off_flags_no_duplicate(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2, 3, 4, 5), echo=True)
    rc, out, err = _run(capsys, 'bus', 'scan', '--port', str(vbus.link), '--ids', '0-6',
                        '--echo', 'off')
    assert rc == 0 and out.split() == ['1', '2', '3', '4', '5'] and 'DUPLICATE' not in out


def test_move_in_radians_uses_the_joint_mapping(make_vbus, capsys, wait_for):
    vbus = make_vbus()
    rc, out, _ = _run(capsys, 'bus', 'move', '--port', str(vbus.link), '2', '0.24', '--radians',
                      '--time-ms', '0')
    assert rc == 0 and 'moving from 415 to 472 units' in out
    assert wait_for(lambda: vbus.servo(2).last_move == (472, 0))


def test_set_id_refuses_a_bus_with_several_servos(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2))
    rc, _, err = _run(capsys, 'bus', 'set-id', '--port', str(vbus.link), '7')
    assert rc == 1 and 'exactly one servo' in err


def test_set_id_renumbers_a_lone_servo(make_vbus, capsys):
    vbus = make_vbus(ids=(1,))
    rc, out, _ = _run(capsys, 'bus', 'set-id', '--port', str(vbus.link), '7')
    assert rc == 0 and 'servo 1 is now servo 7' in out and vbus.servos[0].id == 7


def test_calibrate_home_writes_ros2_params_yaml(make_vbus, capsys, tmp_path):
    vbus = make_vbus()
    vbus.servo(3).position = 560.0
    target = tmp_path / 'homes.yaml'
    rc, _, _ = _run(capsys, 'bus', 'calibrate-home', '--port', str(vbus.link), '-o', str(target))
    params = yaml.safe_load(target.read_text())
    assert rc == 0
    assert params == {'bus': {'ros__parameters': {'ids': [1, 2, 3, 4, 5],
                                                  'homes': [498, 415, 560, 476, 366]}}}


def test_monitor_stops_after_count_refreshes(make_vbus, capsys):
    vbus = make_vbus(ids=(1, 2), faults=Faults(missing={2}))
    rc, out, _ = _run(capsys, 'bus', 'monitor', '--port', str(vbus.link), '--ids', '1,2',
                      '--count', '2', '--period', '0.01', '--timeout', '0.01', '--retries', '0')
    assert rc == 0 and out.count(' id ') == 2
    assert 'no reply' in out and '7.40V' in out


def test_missing_port_is_a_clean_error(capsys, tmp_path):
    rc, _, err = _run(capsys, 'bus', 'scan', '--port', str(tmp_path / 'none'))
    assert rc == 1 and 'cannot open' in err


def test_parse_ids_accepts_lists_and_ranges_and_refuses_junk():
    assert parse_ids('1,3-5') == (1, 3, 4, 5)
    with pytest.raises(EmulatorError, match="'x' is not an ID"):
        parse_ids('1,x')
    with pytest.raises(EmulatorError, match=r'got \[300\]'):
        parse_ids('300')


def _wait(cond, proc, timeout=10.0):
    import time
    deadline = time.monotonic() + timeout
    while not cond():
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)


def test_emulate_prints_the_path_and_unplugs_on_signals(tmp_path):
    link = tmp_path / 'bus'
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    proc = subprocess.Popen(
        [sys.executable, '-c', 'import sys; from worm_cli.cli import main; sys.exit(main())',
         'bus', 'emulate', '--link', str(link), '--ids', '1,2'],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)
    try:
        assert proc.stdout is not None
        assert Path(proc.stdout.readline().strip()) == link and link.is_symlink()
        proc.send_signal(signal.SIGUSR1)
        _wait(lambda: not link.exists(), proc)
        proc.send_signal(signal.SIGUSR2)
        _wait(link.exists, proc)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
        assert not link.exists()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if proc.stdout is not None:
            proc.stdout.close()
