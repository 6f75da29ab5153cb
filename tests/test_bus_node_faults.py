"""The bus node as a process under faults: lost and corrupt replies, limp servos."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tests.support import collect, json_records, ProcessGroup
from tests.test_bus_node import NAMES, PROBE, start_bus, start_pub, start_virtual_bus


@pytest.mark.parametrize('fault', ['drop=0.33,seed=3', 'corrupt=0.25,seed=3'])
def test_under_lost_or_corrupt_replies_joint_states_keep_60_percent_of_the_read_rate(
        procs: ProcessGroup, tmp_path: Path, fault: str) -> None:
    _, link = start_virtual_bus(procs, tmp_path, '--wire-timing', '--fault', fault)
    start_bus(procs, link)
    probe = procs.python('probe', PROBE)
    first, line = collect(probe, 'joint_states', 1)
    states, line = collect(probe, 'joint_states', 150, after=line)
    span = states[-1]['t'] - first[0]['t']
    rate = len(states) / span
    complete = sum(r['name'] == NAMES for r in states) / span
    diag, _ = collect(probe, '/diagnostics', 1, after=line)
    bus = diag[0]['status']['bus']
    print(f'\n{fault}: joint_states {rate:.1f}/s ({complete:.1f}/s complete), read_rate 50; '
          f'bus: {bus["message"]}')
    assert rate >= 0.6 * 50.0
    assert 'positions first' in bus['message'] or int(bus['values']['telemetry_skipped']) == 0



def test_after_a_watchdog_unload_a_partial_command_does_not_snap_the_other_joints_back(
        procs: ProcessGroup, tmp_path: Path) -> None:
    # The repro: unloaded joints fall (limp, 300 units/s towards mid-range); a command
    # of joint_1 alone must hold joints 2-5 where they measure, not drive them to 0.1 rad.
    _, link = start_virtual_bus(procs, tmp_path, '--fault', 'limp=300')
    bus = start_bus(procs, link, 'on_timeout:=unload')
    probe = procs.python('probe', PROBE)
    collect(probe, 'joint_states', 1, lambda r: r['name'] == NAMES)
    start_pub(procs, 'all', [0.1] * 5, 'count:=50').wait_for('sent 50')
    bus.wait_for(r'WARN.*no joint command for .*: unload')
    line = len(probe.lines)
    # joint_5 falls from 0.1 rad (390 units) to mid-range (500): 26 degrees
    _, line = collect(probe, 'joint_states', 1, lambda r: r['name'] == NAMES
                      and r['position'][4] > 0.5, after=line)
    settled, line = collect(probe, 'joint_states', 5, lambda r: r['name'] == NAMES, after=line)
    start_pub(procs, 'one', [0.0], 'names:=[joint_1]', 'count:=10').wait_for('sent 10')
    after, _ = collect(probe, 'joint_states', 25, lambda r: r['name'] == NAMES,
                       after=len(probe.lines))
    during = [r for _, r in json_records(probe, line) if r.get('topic') == 'joint_states']
    held = settled[-1]['position']
    worst = max(abs(r['position'][i] - held[i]) for r in during + after for i in (1, 2, 3, 4))
    print(f'\nunnamed joints after the partial command: worst move {math.degrees(worst):.1f} deg')
    assert worst < math.radians(3.0)  # the stale 0.1 rad targets were 14-26 degrees away
