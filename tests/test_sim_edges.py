"""The sim's edges as processes: no PyBullet banner, and a GUI twin with no display refused."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest

from tests.support import executable, ProcessGroup, WORM


TWIN = executable('twin', 'worm_sim')
BANNER = 'pybullet build time'


def test_a_sim_command_prints_no_pybullet_banner() -> None:
    out = subprocess.run([WORM, 'sim', 'steps', '--cycles', '1', '--rate', '240',
                          '--iterations', '10', '--json'], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('{') and BANNER not in out.stdout + out.stderr


def test_the_twin_node_starts_without_a_pybullet_banner(procs: ProcessGroup) -> None:
    node = procs.start('twin', [TWIN, '--ros-args', '-r', '__ns:=/worm'])
    node.wait_for('twin up', timeout=30)
    node.signal(signal.SIGTERM)
    assert node.wait() == 0
    assert BANNER not in node.output


@pytest.mark.parametrize('display', [None, ':97'], ids=['unset', 'no-server'])
def test_a_gui_twin_without_a_display_logs_one_fatal_line_and_exits_1(
        procs: ProcessGroup, display: str | None) -> None:
    procs.env.pop('WAYLAND_DISPLAY', None)
    if display is None:
        procs.env.pop('DISPLAY', None)
    else:
        procs.env['DISPLAY'] = display
    start = time.monotonic()
    node = procs.start('twin', [TWIN, '--ros-args', '-p', 'gui:=true'])
    assert node.wait(timeout=30) == 1
    took = time.monotonic() - start
    fatal = [line for line in node.lines if 'FATAL' in line]
    cause = 'DISPLAY is unset' if display is None else f'X server {display} refused'
    assert len(fatal) == 1, node.output
    assert f'twin cannot start: gui: true needs a display: {cause}' in fatal[0]
    assert 'run headless (gui:=false)' in fatal[0]
    assert 'Traceback' not in node.output and 'cannot connect to X server' not in node.output
    assert BANNER not in node.output
    assert took < 20, f'took {took:.1f} s'
