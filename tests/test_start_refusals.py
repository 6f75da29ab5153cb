"""A node that refuses its start-up parameters: one FATAL line with the cause, exit 1."""

from __future__ import annotations

import pytest

from tests.support import executable, ProcessGroup


@pytest.mark.parametrize(('node', 'package', 'param', 'says'), [
    ('controller', 'worm_control', 'law:=pdd',
     "invalid controller parameters: law 'pdd' is not one of pd, pid, fpid, smc"),
    ('planner', 'worm_gait', 'rate:=-1',
     "invalid planner parameters: Trying to set parameter 'rate' to '-1' of type 'INTEGER'"),
    ('bus', 'worm_driver', 'baud:=-5', 'invalid bus parameters: baud = -5 is out of range'),
    ('twin', 'worm_sim', 'surface:=woood', "unknown surface 'woood'; presets:"),
])
def test_a_refused_start_up_parameter_is_one_fatal_line_then_exit_1(
        procs: ProcessGroup, node: str, package: str, param: str, says: str) -> None:
    proc = procs.start(node, [executable(node, package), '--ros-args', '-p', param])
    assert proc.wait(60) == 1, proc.output
    fatal = [line for line in proc.output.splitlines() if '[FATAL]' in line]
    assert len(fatal) == 1 and says in fatal[0], proc.output
    assert 'Traceback' not in proc.output, proc.output
