"""The bus node at its edges, as a process: an unreachable port, a Ctrl-C after the bus went."""

from __future__ import annotations

from pathlib import Path
import re
import signal
import time

from tests.support import executable, ProcessGroup


VIRTUAL_BUS = executable('virtual_bus')


def test_an_unreachable_port_is_an_error_on_the_console_at_once(procs: ProcessGroup,
                                                                tmp_path: Path) -> None:
    port = str(tmp_path / 'ttyUSB9')
    bus = procs.worm('bus', 'run', 'worm_driver', 'bus', '--ros-args', '-p', f'port:={port}')
    bus.wait_for(r'bus up on ')
    up = time.monotonic()
    line = bus.wait_for(rf'ERROR.*bus: port {re.escape(port)} unavailable: cannot open', 3.0)
    took = time.monotonic() - up
    print(f'\nunreachable port: ERROR {took:.3f} s after "bus up": {line.string}')
    assert took < 2.0
    assert 'No such file or directory' in line.string


def test_ctrl_c_after_the_virtual_bus_went_logs_no_error_and_a_true_shutdown_line(
        procs: ProcessGroup, tmp_path: Path) -> None:
    link = str(tmp_path / 'ttyV0')
    emu = procs.start('virtual_bus', [VIRTUAL_BUS, '--link', link])
    emu.wait_for(re.escape(link))
    bus = procs.worm('bus', 'run', 'worm_driver', 'bus', '--ros-args', '-p', f'port:={link}')
    bus.wait_for(r'bus: connected to ')
    bus.wait_for(r'bus up on ')  # the node is spinning: a SIGINT now is a shutdown, not a start
    emu.signal(signal.SIGINT)  # as a launch's Ctrl-C: the bus first, the node right after
    bus.signal(signal.SIGINT)
    assert emu.wait(timeout=10) == 0 and bus.wait(timeout=15) == 0
    assert not re.search(r'\bERROR\b', bus.output), bus.output
    shut = bus.wait_for(r'bus shut down: ', 1.0).string
    # whichever went first, the line says what happened to the hold
    assert re.search(r'not sent|port was unavailable|sent to every servo', shut), shut
