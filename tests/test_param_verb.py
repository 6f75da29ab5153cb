"""``worm param`` against a running node, on the active runtime (no ``ros2`` command needed)."""

from __future__ import annotations

from tests.support import ProcessGroup


def test_param_get_set_and_refusal_with_reason(procs: ProcessGroup) -> None:
    ctl = procs.worm('controller', 'run', 'worm_control', 'controller', '--ros-args',
                     '-r', '__ns:=/worm')
    ctl.wait_for('controller up')
    get = procs.worm('get', 'param', 'get', '/worm/controller', 'law')
    assert get.wait(30) == 0
    get.wait_for('String value is: pd')
    bad = procs.worm('bad', 'param', 'set', '/worm/controller', 'law', 'foo')
    assert bad.wait(30) == 1
    bad.wait_for("Setting parameter failed: law 'foo' is not one of")
    good = procs.worm('good', 'param', 'set', '/worm/controller', 'law', 'pid')
    assert good.wait(30) == 0
    ctl.wait_for('reconfigured: law')
    dump = procs.worm('dump', 'param', 'dump', '/worm/controller')
    assert dump.wait(30) == 0
    assert '    law: pid' in dump.lines


def test_param_on_a_missing_node_says_so(procs: ProcessGroup) -> None:
    get = procs.worm('get', 'param', 'get', '/nobody', 'x', '--timeout', '1')
    assert get.wait(30) == 1
    get.wait_for('node /nobody not found')
