"""``worm demo`` says the cause at once: a node that dies, a GUI without a display."""

from __future__ import annotations

from pathlib import Path
import time

from tests.support import ProcessGroup


def test_a_node_that_dies_stops_the_demo_at_once_with_its_own_last_lines(
        procs: ProcessGroup, tmp_path: Path) -> None:
    start = time.monotonic()
    demo = procs.worm('demo', 'demo', '--cycles', '1', '--surface', 'woood',
                      '--out', str(tmp_path / 'demo'))
    assert demo.wait(60) == 1, demo.output
    took = time.monotonic() - start
    assert took < 30, f'{took:.1f} s: the demo waited for its timeout'  # the timeout is 60 s
    failed = demo.wait_for(r'FAILED: (twin-\d+) died; \1\'s last lines').group(1)
    after = demo.output.split('last lines', 1)[1]
    assert "unknown surface 'woood'" in after, demo.output
    assert all(f'[{failed}]' in line for line in after.splitlines()[1:] if line.strip())
    assert 'msgs (' not in after      # no recorder progress lines instead of the cause


def test_gui_without_a_display_is_refused_before_anything_starts(
        procs: ProcessGroup, tmp_path: Path) -> None:
    demo = procs.worm('demo', 'demo', '--gui', '--out', str(tmp_path / 'demo'), DISPLAY='',
                      WAYLAND_DISPLAY='')
    assert demo.wait(30) == 2, demo.output
    assert 'worm demo: error: --gui needs a display, and DISPLAY is unset' in demo.output
    assert not (tmp_path / 'demo').exists()


TALKER = Path(__file__).parent / 'nodes' / 'talker.py'


def test_a_second_system_on_the_domain_is_refused_before_the_demo_starts_its_own(
        procs: ProcessGroup, tmp_path: Path) -> None:
    other = procs.python('other', TALKER, '--ros-args', '-r', '__ns:=/worm', '-p', 'rate:=20.0')
    other.wait_for('talker up')
    demo = procs.worm('demo', 'demo', '--cycles', '1', '--check-time', '5',
                      '--out', str(tmp_path / 'demo'))
    assert demo.wait(60) == 1, demo.output
    assert 'another /worm system is running on ROS_DOMAIN_ID' in demo.output
    assert '/worm/joint_states' in demo.output and 'ROS_DOMAIN_ID=' in demo.output
    assert 'starting: worm' not in demo.output      # nothing of ours was launched


def test_a_node_warns_when_another_publisher_of_its_own_topic_appears(
        procs: ProcessGroup) -> None:
    from tests.support import executable
    ctl = procs.start('controller', [executable('controller', 'worm_control'), '--ros-args',
                                     '-r', '__ns:=/worm'])
    ctl.wait_for('controller up')
    procs.python('other', TALKER, '--ros-args', '-r', '__ns:=/worm',
                 '-r', 'joint_states:=joint_commands')
    ctl.wait_for(r'\[WARN\].*another publisher of /worm/joint_commands appeared \(2 in all\)',
                 timeout=30)


def test_demo_with_the_live_view_prints_its_address_and_keeps_real_time(
        procs: ProcessGroup, tmp_path: Path) -> None:
    import json
    import socket
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    demo = procs.worm('demo', 'demo', '--cycles', '1', '--view', '--view-port', str(port),
                      '--out', str(tmp_path / 'demo'))
    assert demo.wait(180) == 0, demo.output
    demo.wait_for(rf'live view: ws://127\.0\.0\.1:{port}')
    report = json.loads((tmp_path / 'demo' / 'report.json').read_text())
    assert report['valid'], report['problem']
    assert report['twin']['dropped_s'] == 0.0
    # The demo's Ctrl-C of its launch is a clean stop: no false alarm in any node's log.
    log = (tmp_path / 'demo' / 'launch.log').read_text()
    alarms = [line for line in log.splitlines()
              if any(w in line for w in ('[ERROR]', '[FATAL]', 'Traceback', 'Failed to publish'))]
    assert not alarms, '\n'.join(alarms)
