"""The similar names a wait for an absent topic or node names (``worm_cli.graph_hints``)."""

from __future__ import annotations

import io

from worm_cli.graph_hints import closest_first, HINT_AFTER_S, similar_names, WaitHint


TOPICS = ['/parameter_events', '/rosout', '/worm/joint_states', '/worm/joint_cmd',
          '/worm/gait/status']


def test_the_same_last_segment_in_another_namespace_is_similar() -> None:
    assert similar_names('/joint_states', TOPICS) == ['/worm/joint_states']
    assert similar_names('/robot/worm/joint_states', TOPICS) == ['/worm/joint_states']


def test_a_close_last_segment_is_similar_but_a_shared_namespace_alone_is_not() -> None:
    assert similar_names('/worm/joint_state', TOPICS) == ['/worm/joint_states']
    assert similar_names('/worm/gait/statuss', TOPICS) == ['/worm/gait/status']
    assert similar_names('/worm/battery', TOPICS) == []


def test_similar_names_leave_out_the_name_itself_and_keep_to_the_limit() -> None:
    names = [f'/ns{i}/odom' for i in range(8)] + ['/odom']
    found = similar_names('/odom', names, limit=3)
    assert found == ['/ns0/odom', '/ns1/odom', '/ns2/odom']


def test_closest_first_keeps_every_name_with_the_closest_first() -> None:
    nodes = ['/a', '/listener', '/worm/controller', '/worm/twin', '/worm/twin']
    ordered = closest_first('/twin', nodes)
    assert ordered[0] == '/worm/twin'
    assert sorted(ordered) == ['/a', '/listener', '/worm/controller', '/worm/twin']


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def _hint(names: list[str], present: list[bool], clock: _Clock,
          out: io.StringIO) -> WaitHint:
    return WaitHint('no publisher of /joint_states yet', '/joint_states',
                    lambda: present[0], lambda: names, out=out, clock=clock)


def test_the_hint_comes_when_due_once() -> None:
    clock, out = _Clock(), io.StringIO()
    hint = _hint(TOPICS, [False], clock, out)
    assert hint.due_in() == HINT_AFTER_S
    clock.now += HINT_AFTER_S - 0.1
    hint.poll()
    assert out.getvalue() == ''
    clock.now += 0.1
    hint.poll()
    clock.now += 10.0
    hint.poll()
    assert out.getvalue() == ('no publisher of /joint_states yet; similar topics: '
                              '/worm/joint_states\n')
    assert hint.due_in() is None


def test_no_hint_once_the_topic_is_there_and_a_late_similar_name_is_named() -> None:
    clock, out = _Clock(), io.StringIO()
    present = [True]
    hint = _hint(TOPICS, present, clock, out)
    clock.now += HINT_AFTER_S
    hint.poll()
    assert out.getvalue() == ''
    names: list[str] = ['/rosout']
    late = _hint(names, [False], clock, out)
    clock.now += HINT_AFTER_S
    late.poll()
    assert out.getvalue() == '' and late.due_in() is None   # nothing similar yet
    names.append('/robot/joint_states')
    late.poll()
    assert out.getvalue() == ''     # looks again once per RECHECK_S at most
    clock.now += 1.0
    late.poll()
    assert out.getvalue().endswith('similar topics: /robot/joint_states\n')
