"""``worm bus`` at its edges: a scan under one bad reply, a move to nobody, a bad link, units."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

from worm_cli.cli import main
from worm_driver.virtual import Faults


class PlannedFaults(Faults):
    """Faults by plan: the next replies of an ID dropped or corrupted, in the planned order."""

    def __init__(self, plan: dict[int, list[str]]) -> None:
        super().__init__()
        self.plan = plan

    def mangle(self, reply: bytes) -> bytes | None:
        todo = self.plan.get(reply[2], [])
        fault = todo.pop(0) if todo else ''
        if fault == 'drop':
            return None
        if fault == 'corrupt':
            return reply[:5] + bytes([reply[5] ^ 0x04]) + reply[6:]
        return reply


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_scan_asks_a_corrupted_reply_again_and_flags_nothing(make_vbus, capsys):
    vbus = make_vbus(faults=PlannedFaults({4: ['corrupt']}))
    rc, out, err = _run(capsys, 'bus', 'scan', '--port', str(vbus.link), '--ids', '0-9')
    assert (rc, out.split()) == (0, ['1', '2', '3', '4', '5']), out + err
    assert '5 servo(s) answered of 10 ID(s) asked; 1 needed retries' in err


def test_scan_asks_a_dropped_reply_again_and_finds_the_servo(make_vbus, capsys):
    vbus = make_vbus(faults=PlannedFaults({3: ['drop']}))
    rc, out, err = _run(capsys, 'bus', 'scan', '--port', str(vbus.link), '--ids', '0-9')
    assert (rc, out.split()) == (0, ['1', '2', '3', '4', '5']), out + err
    assert '1 needed retries' in err


def test_move_to_an_absent_servo_fails_naming_it(make_vbus, capsys):
    vbus = make_vbus()
    rc, out, err = _run(capsys, 'bus', 'move', '--port', str(vbus.link), '9', '500',
                        '--timeout', '0.01', '--retries', '0')
    assert rc == 1 and 'moving' not in out
    assert err.count('\n') == 1 and 'servo 9 did not answer' in err and 'not moved' in err


def test_emulate_with_a_link_in_a_missing_folder_is_a_one_line_usage_error(tmp_path):
    link = tmp_path / 'nonexistentdir' / 'x'
    proc = subprocess.run(
        [sys.executable, '-c', 'import sys; from worm_cli.cli import main; sys.exit(main())',
         'bus', 'emulate', '--link', str(link)], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f'worm bus emulate: error: cannot link the virtual bus at {link}: folder '
        f'{link.parent} does not exist']
    assert not Path(link).parent.exists()


def test_read_shows_units(make_vbus, capsys):
    vbus = make_vbus(ids=(1,))
    rc, out, _ = _run(capsys, 'bus', 'read', '--port', str(vbus.link), '--ids', '1')
    lines = {line.split()[0]: line.split(None, 1)[1] for line in out.splitlines()[1:]}
    assert rc == 0 and out.splitlines()[0] == 'servo 1: (joint_1)'
    assert lines['voltage'] == '7400 mV = 7.40 V'
    assert lines['temperature'].endswith(' °C') and lines['temperature_limit'] == '85 °C'
    assert lines['position'] == '498 units = 119.52° (joint_1 +0.000 rad)'
    assert lines['angle_limits'] == '0..1000 units = 0.00..240.00°'
    assert lines['voltage_limits'] == '4500..12000 mV = 4.50..12.00 V'
    assert lines['mode'] == '0 (servo)' and lines['offset'] == '0 units = +0.00°'
