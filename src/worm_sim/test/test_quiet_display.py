"""PyBullet's banner kept off the output, and a GUI refused with the reason where none can open."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from worm_sim.display import display_problem, gui_refusal, x_server_accepts
from worm_sim.quiet import drop_all, drop_banner, filtered


def test_importing_the_world_prints_no_pybullet_banner() -> None:
    out = subprocess.run([sys.executable, '-c', 'import worm_sim.world'], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout == '' and 'pybullet build time' not in out.stderr


def test_a_filter_drops_the_banner_keeps_the_rest_and_restores_the_descriptors(
        capfd: pytest.CaptureFixture[str]) -> None:
    before = (os.fstat(1).st_ino, os.fstat(2).st_ino)
    with filtered((1, 2), drop_banner):
        os.write(2, b'pybullet build time: Jan 29 2025\n')   # at descriptor level, as C does
        os.write(2, b'a C warning\n')
        os.write(1, b'data\n')
        assert os.fstat(1).st_ino != before[0]
    assert (os.fstat(1).st_ino, os.fstat(2).st_ino) == before
    out, err = capfd.readouterr()
    assert (out, err) == ('data\n', 'a C warning\n')


def test_a_filter_restores_the_descriptor_when_its_block_raises(
        capfd: pytest.CaptureFixture[str]) -> None:
    before = os.fstat(1).st_ino
    with pytest.raises(RuntimeError, match='boom'), filtered((1,), drop_all):
        os.write(1, b'argv[0]=\n')
        raise RuntimeError('boom')
    assert os.fstat(1).st_ino == before
    os.write(1, b'after\n')
    assert capfd.readouterr().out == 'after\n'


def test_a_closed_descriptor_is_left_alone() -> None:
    spare = os.dup(1)
    os.close(spare)
    with filtered((spare,), drop_all):
        pass


@pytest.mark.parametrize(('environ', 'accepts', 'expected'), [
    ({}, True, 'DISPLAY is unset'),
    ({'DISPLAY': ''}, True, 'DISPLAY is unset'),
    ({'WAYLAND_DISPLAY': 'wayland-0'}, True,
     'DISPLAY is unset (WAYLAND_DISPLAY=wayland-0 is set, but the GUI is an X11 window: '
     'XWayland sets DISPLAY)'),
    ({'DISPLAY': ':97'}, False, 'X server :97 refused the connection'),
    ({'DISPLAY': ':0'}, True, None),
    ({'DISPLAY': ':0'}, None, None),     # no libX11 to ask: PyBullet's GUI will say
])
def test_display_problem_names_the_cause(environ: dict[str, str], accepts: bool | None,
                                         expected: str | None) -> None:
    assert display_problem(environ, 'linux', lambda d: accepts) == expected


def test_other_platforms_need_no_x_server() -> None:
    assert display_problem({}, 'darwin') is None


def test_a_display_without_a_server_is_refused_by_libx11() -> None:
    assert x_server_accepts(':97') in (False, None)    # None: no libX11 here


def test_the_refusal_says_what_to_do() -> None:
    text = gui_refusal('DISPLAY is unset')
    assert text.startswith('gui: true needs a display: DISPLAY is unset; run headless '
                           '(gui:=false)')
    assert 'set DISPLAY' in text


def test_a_gui_world_without_a_display_raises_a_display_error_not_exit() -> None:
    code = ('from worm_sim.errors import DisplayError\n'
            'from worm_sim.world import PhysicsConfig, World\n'
            'try:\n'
            '    World(physics=PhysicsConfig(gui=True))\n'
            'except DisplayError as err:\n'
            '    print(err)\n')
    env = {k: v for k, v in os.environ.items() if k not in ('DISPLAY', 'WAYLAND_DISPLAY')}
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('gui: true needs a display: DISPLAY is unset; run headless')
    assert 'cannot connect to X server' not in out.stderr
