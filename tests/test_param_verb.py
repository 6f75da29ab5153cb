"""
``worm param`` against a running node, over the DDS backend's parameter services.

Under rclpy ``worm param`` hands over to ``ros2 param``, which exits 0 after a refusal and says
"Node not found" for a missing node; the tests accept its wording there.
"""

from __future__ import annotations

from tests.support import ProcessGroup
from worm_common import ros


RCLPY = ros.BACKEND == 'rclpy'


def test_param_get_set_and_refusal_with_reason(procs: ProcessGroup) -> None:
    ctl = procs.worm('controller', 'run', 'worm_control', 'controller', '--ros-args',
                     '-r', '__ns:=/worm')
    ctl.wait_for('controller up')
    get = procs.worm('get', 'param', 'get', '/worm/controller', 'law')
    assert get.wait(30) == 0
    get.wait_for('String value is: pd')
    bad = procs.worm('bad', 'param', 'set', '/worm/controller', 'law', 'foo')
    assert bad.wait(30) in ((0, 1) if RCLPY else (1,))
    bad.wait_for("Setting parameter failed: law 'foo' is not one of")
    good = procs.worm('good', 'param', 'set', '/worm/controller', 'law', 'pid')
    assert good.wait(30) == 0
    ctl.wait_for('reconfigured: law')
    dump = procs.worm('dump', 'param', 'dump', '/worm/controller')
    assert dump.wait(30) == 0
    assert '    law: pid' in dump.lines


def test_param_on_a_missing_node_says_so(procs: ProcessGroup) -> None:
    get = procs.worm('get', 'param', 'get', '/nobody', 'x', '--timeout', '1')
    assert get.wait(30) in ((0, 1) if RCLPY else (1,))
    get.wait_for('Node not found' if RCLPY else 'node /nobody not found')
