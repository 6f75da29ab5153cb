"""
``worm topic`` and ``worm param`` on names the graph does not have, and ``worm topic info``.

A wait for an absent topic names the similar ones; ``param`` on an absent node fails within
the discovery wait and lists the nodes there are; node names are checked as node names.
"""

from __future__ import annotations

from pathlib import Path
import re
import time

from tests.support import Proc, ProcessGroup


NODES = Path(__file__).parent / 'nodes'
WORM_NS = ('-r', '__ns:=/worm')


def _running(proc: Proc) -> bool:
    return proc.popen.poll() is None


def test_waits_on_a_wrong_namespace_name_the_similar_topic_once(procs: ProcessGroup) -> None:
    procs.python('talker', NODES / 'talker.py', '--ros-args', *WORM_NS).wait_for('talker up')
    procs.python('listener', NODES / 'listener.py', '--ros-args', *WORM_NS,
                 '-r', 'joint_states:=joint_cmd').wait_for('listener up')
    hint = 'no publisher of /joint_states yet; similar topics: /worm/joint_states'
    # (argv, the line that says it waits, the hint), started one after the other; the typed
    # echo last: its subscription puts /joint_states in the graph, which ends the type waits
    # of echo and hz (as ros2cli's).
    waits: dict[str, tuple[tuple[str, ...], str | None, str]] = {
        'echo': (('topic', 'echo', '/joint_states', '--once'),
                 'does not appear to be published', hint),
        'hz': (('topic', 'hz', '/joint_states'), 'does not appear to be published', hint),
        'pub': (('topic', 'pub', '--once', '--max-wait-time-secs', '60', '/joint_cmd',
                 'sensor_msgs/msg/JointState', '{name: [a]}'),
                'Waiting for at least 1 matching subscription',
                'no subscriber of /joint_cmd yet; similar topics: /worm/joint_cmd'),
        'echo typed': (('topic', 'echo', 'joint_states', 'sensor_msgs/msg/JointState'), None,
                       hint),
    }
    started: dict[str, Proc] = {}
    for name, (argv, waiting, expected) in waits.items():  # one by one: each hint's delay
        started[name] = proc = procs.worm(name, *argv)
        if waiting is not None:
            proc.wait_for(waiting, timeout=30)
        t0 = time.monotonic()   # the hint comes a few seconds after the wait began
        proc.wait_for(re.escape(expected), timeout=30)
        assert time.monotonic() - t0 > 1.5, f'{name}: the hint came at once'
    for name, proc in started.items():
        assert _running(proc), f'{name} stopped waiting: {proc.output}'
        assert proc.lines.count(waits[name][2]) == 1, proc.output


def test_param_on_an_absent_node_fails_soon_and_lists_the_closest_first(
        procs: ProcessGroup) -> None:
    procs.python('twin', NODES / 'talker.py', '--ros-args', *WORM_NS,
                 '-r', '__node:=twin').wait_for('talker up')
    procs.python('listener', NODES / 'listener.py').wait_for('listener up')
    t0 = time.monotonic()
    listing = procs.worm('list', 'param', 'list', '/twin')
    assert listing.wait(30) == 1, listing.output
    took = time.monotonic() - t0
    found = listing.wait_for(r'node /twin not found .*closest first: (.*)$').group(1)
    assert found.split(', ')[:2] == ['/worm/twin', '/listener'], listing.output
    assert took < 10.0, f'{took:.1f} s (the 10 s service timeout is for a node in the graph)'


def test_param_takes_a_relative_node_name(procs: ProcessGroup) -> None:
    procs.python('twin', NODES / 'talker.py', '--ros-args', *WORM_NS,
                 '-r', '__node:=twin', '-p', 'rate:=12.5').wait_for('talker up')
    get = procs.worm('get', 'param', 'get', 'worm/twin', 'rate')
    assert get.wait(30) == 0, get.output
    get.wait_for('Double value is: 12.5')


def test_param_refuses_a_bad_node_name_as_a_node_name(procs: ProcessGroup) -> None:
    get = procs.worm('get', 'param', 'get', 'worm/2twin', 'rate')
    assert get.wait(30) == 2, get.output
    get.wait_for(r"'worm/2twin' is not a valid node name.*node name must not start with a num")
    assert 'topic' not in get.output


def test_topic_info_shows_two_systems_publishing_one_topic(procs: ProcessGroup) -> None:
    procs.python('talker', NODES / 'talker.py').wait_for('talker up')
    procs.python('twin talker', NODES / 'talker.py', '--ros-args', '-p', 'reliable:=false',
                 '-p', 'rate:=5.0').wait_for('talker up')
    procs.python('listener', NODES / 'listener.py').wait_for('listener up')
    # --wait 3: at Fast DDS's own discovery defaults a loaded machine took over 3 s to show
    # the second talker; worm_common's profile (worm_common.fastdds) announces every 0.1 s.
    info = procs.worm('info', 'topic', 'info', 'joint_states', '--wait', '3')
    assert info.wait(30) == 0, info.output
    pubs = info.lines.index('Publisher count: 2')
    subs = info.lines.index('Subscription count: 1')
    assert info.lines[0] == 'Type: sensor_msgs/msg/JointState'
    publishers = info.lines[pubs + 1:pubs + 3]
    assert all(line.startswith('  /talker [sensor_msgs/msg/JointState] ') for line in publishers)
    # Reliability and durability; the history too where the runtime knows it (rclpy: UNKNOWN).
    assert sorted(line.split('] ')[1].split(', ')[:2] for line in publishers) == [
        ['BEST_EFFORT', 'VOLATILE'], ['RELIABLE', 'VOLATILE']], info.output
    assert info.lines[pubs + 3].startswith('note: publishers of the same node name in more '
                                           'than one participant (/talker in 2)')
    assert info.lines[subs + 1].startswith('  /listener [sensor_msgs/msg/JointState] RELIABLE')
    verbose = procs.worm('info -v', 'topic', 'info', '-v', '/joint_states', '--wait', '3')
    assert verbose.wait(30) == 0, verbose.output
    assert verbose.lines.count('Node name: talker') == 2, verbose.output
    assert verbose.lines.count('Endpoint type: PUBLISHER') == 2
    assert '  Reliability: BEST_EFFORT' in verbose.lines
    unknown = procs.worm('unknown', 'topic', 'info', '/worm/joint_states')
    assert unknown.wait(30) == 1, unknown.output
    unknown.wait_for(r"Unknown topic '/worm/joint_states'; similar topics: /joint_states")
