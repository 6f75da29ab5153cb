"""Actions on the built-in runtime: rclpy.action's API, rcl_action's state machine and wire."""

from __future__ import annotations

import json
from pathlib import Path
import time
from typing import Any, Callable

import pytest

from worm_dds.action import (
    ActionClient,
    ActionServer,
    CancelResponse,
    Future,
    GoalResponse,
    GoalTransitionError,
)
from worm_dds.executor import SingleThreadedExecutor
from worm_dds.typesupport import message_class, type_hash


ROOT = Path(__file__).resolve().parents[3]
WALK = 'worm_msgs/action/Walk'


def spin_until(executor: SingleThreadedExecutor, done: Callable[[], object],
               timeout: float = 5.0) -> None:
    end = time.monotonic() + timeout
    while not done() and time.monotonic() < end:
        executor.spin_once(0.1)
    assert done(), 'timed out'


@pytest.fixture
def pair(node_factory) -> Any:
    server_node, client_node = node_factory('server', namespace='/worm'), node_factory('client')
    executor = SingleThreadedExecutor()
    executor.add_node(server_node)
    executor.add_node(client_node)
    yield server_node, client_node, executor
    executor.shutdown()


def test_walk_types_hash_as_rosidl_generates_them() -> None:
    generated = ROOT / '.venv' / 'share' / 'worm_msgs' / 'action' / 'Walk.json'
    if not generated.is_file():
        pytest.skip('worm_msgs is not built into .venv (./dev setup)')
    hashes = {h['type_name']: h['hash_string']
              for h in json.loads(generated.read_text())['type_hashes']}
    for part in ('Goal', 'Result', 'Feedback', 'FeedbackMessage', 'SendGoal_Request',
                 'SendGoal_Response', 'GetResult_Request', 'GetResult_Response'):
        assert type_hash(f'{WALK}_{part}') == hashes[f'{WALK}_{part}'], part


def test_endpoints_have_rcl_action_names_types_and_qos(pair) -> None:
    server_node, client_node, executor = pair
    walk = message_class(WALK)
    ActionServer(server_node, walk, 'walk', lambda handle: walk.Result())
    topics = dict(client_node.get_topic_names_and_types())
    assert topics['/worm/walk/_action/feedback'] == [f'{WALK}_FeedbackMessage']
    assert topics['/worm/walk/_action/status'] == ['action_msgs/msg/GoalStatusArray']
    status = client_node.get_publishers_info_by_topic('/worm/walk/_action/status')
    qos = status[0].qos_profile
    assert (int(qos.reliability), int(qos.durability), qos.depth) == (1, 1, 1)
    names = {name for _kind, name, _type, _sample in client_node.context.graph.endpoints()}
    for service in ('send_goal', 'cancel_goal', 'get_result'):
        assert f'rq/worm/walk/_action/{service}Request' in names
        assert f'rr/worm/walk/_action/{service}Reply' in names


def test_goal_feedback_result_and_refused_cancel(pair) -> None:
    server_node, client_node, executor = pair
    walk = message_class(WALK)
    handles: list[Any] = []

    def execute(handle: Any) -> Any:
        handle.publish_feedback(walk.Feedback(cycle=1, phase='home->A'))
        handle.succeed()
        return walk.Result(cycles_done=2, outcome=1, reason='done')
    ActionServer(server_node, walk, 'walk', execute,
                 handle_accepted_callback=handles.append,
                 goal_callback=lambda g: GoalResponse.ACCEPT if g.cycles else GoalResponse.REJECT)
    client = ActionClient(client_node, walk, '/worm/walk')
    assert client.wait_for_server(5.0)
    rejected = client.send_goal_async(walk.Goal(cycles=0))
    spin_until(executor, rejected.done)
    assert not rejected.result().accepted
    feedback: list[Any] = []
    sent = client.send_goal_async(walk.Goal(cycles=2), feedback_callback=feedback.append)
    spin_until(executor, sent.done)
    handle = sent.result()
    assert handle.accepted
    spin_until(executor, lambda: handle.status == 1)         # ACCEPTED, from the status topic
    cancel = handle.cancel_goal_async()                      # no cancel callback: refused
    spin_until(executor, cancel.done)
    assert cancel.result().return_code == 1 and not cancel.result().goals_canceling
    result = handle.get_result_async()
    handles[0].execute()
    spin_until(executor, lambda: result.done() and feedback)
    assert result.result().status == 4                       # SUCCEEDED
    assert result.result().result.reason == 'done'
    assert feedback[0].feedback.phase == 'home->A'


def test_accepted_cancel_and_a_coroutine_execute(pair) -> None:
    server_node, client_node, executor = pair
    walk = message_class(WALK)
    finish = Future()

    async def execute(handle: Any) -> Any:
        await finish
        handle.canceled()
        return walk.Result(outcome=2)
    ActionServer(server_node, walk, 'walk', execute,
                 cancel_callback=lambda handle: CancelResponse.ACCEPT)
    client = ActionClient(client_node, walk, '/worm/walk')
    assert client.wait_for_server(5.0)
    sent = client.send_goal_async(walk.Goal(cycles=1))
    spin_until(executor, sent.done)
    handle = sent.result()
    cancel = handle.cancel_goal_async()
    spin_until(executor, cancel.done)
    assert cancel.result().return_code == 0 and len(cancel.result().goals_canceling) == 1
    spin_until(executor, lambda: handle.status == 3)         # CANCELING
    result = handle.get_result_async()
    executor.spin_once(0.2)
    assert not result.done()
    finish.set_result(True)
    spin_until(executor, result.done)
    assert (result.result().status, result.result().result.outcome) == (5, 2)


def test_unknown_goal_result_and_illegal_transition(pair) -> None:
    server_node, client_node, executor = pair
    walk = message_class(WALK)
    handles: list[Any] = []
    ActionServer(server_node, walk, 'walk', lambda h: walk.Result(),
                 handle_accepted_callback=handles.append)
    client = ActionClient(client_node, walk, '/worm/walk')
    assert client.wait_for_server(5.0)
    sent = client.send_goal_async(walk.Goal(cycles=1))
    spin_until(executor, sent.done)
    with pytest.raises(GoalTransitionError, match='succeed is not allowed in state ACCEPTED'):
        handles[0].succeed()
    uuid_cls = message_class('unique_identifier_msgs/msg/UUID')
    other = type(sent.result())(client, uuid_cls(uuid=bytes(range(16))),
                                walk.Impl.SendGoalService.Response(accepted=True))
    unknown = other.get_result_async()
    spin_until(executor, unknown.done)
    assert unknown.result().status == 0                      # UNKNOWN
