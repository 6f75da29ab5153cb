"""The planner's ``walk`` action as processes: a goal walks, a cancel stops home, bad goals fail.

Runs on the runtime of the environment (``./dev test`` runs the system tests on both).
"""

from __future__ import annotations

import json
from pathlib import Path
import re

from tests.support import Proc, ProcessGroup


#: A client on worm_common.ros: sends a goal, cancels it after the first feedback, prints JSON.
CANCEL_CLIENT = '''
import json, sys, time
from worm_common import messages, ros
ros.init(args=[])
node = ros.Node('walk_canceler')
walk = messages.get('worm_msgs/action/Walk')
client = ros.ActionClient(node, walk, '/worm/walk')
def spin_until(done, timeout):
    end = time.monotonic() + timeout
    while not done() and time.monotonic() < end:
        ros.spin_once(node, timeout_sec=0.1)
    assert done(), 'timed out'
spin_until(client.server_is_ready, 20)
feedback = []
sent = client.send_goal_async(walk.Goal(cycles=0), feedback_callback=feedback.append)
spin_until(sent.done, 10)
handle = sent.result()
spin_until(lambda: feedback, 10)
canceled = handle.cancel_goal_async()
spin_until(canceled.done, 10)
result = handle.get_result_async()
spin_until(result.done, 20)
r = result.result()
print(json.dumps({'accepted': handle.accepted, 'canceling': len(canceled.result().goals_canceling),
                  'status': int(r.status), 'outcome': int(r.result.outcome),
                  'reason': r.result.reason, 'feedback': len(feedback)}), flush=True)
'''


def planner(procs: ProcessGroup, **env: str) -> Proc:
    proc = procs.worm('planner', 'run', 'worm_gait', 'planner', '--ros-args', '-r',
                      '__ns:=/worm', '-p', 'phase_time:=0.3', **env)
    proc.wait_for(r'planner up')
    return proc


def send_goal(procs: ProcessGroup, goal: str, *extra: str, **env: str) -> Proc:
    return procs.worm('goal', 'action', 'send_goal', '/worm/walk', 'worm_msgs/action/Walk',
                      goal, '--timeout', '40', *extra, **env)


def test_two_cycles_give_feedback_and_succeed(procs: ProcessGroup) -> None:
    planner(procs)
    goal = send_goal(procs, '{cycles: 2}', '--feedback')
    assert goal.wait(60) == 0, goal.output
    out = goal.output
    assert 'Goal accepted with ID' in out
    assert out.count('Feedback:') >= 3
    assert re.search(r'phase: home->A', out)
    assert re.search(r'cycles_done: 2, displacement: 0\.04, outcome: 1', out)
    assert out.rstrip().endswith('Goal finished with status: SUCCEEDED')


def test_cancel_returns_home_and_says_canceled(procs: ProcessGroup, tmp_path: Path) -> None:
    plan = planner(procs)
    script = tmp_path / 'cancel_client.py'
    script.write_text(CANCEL_CLIENT)
    client = procs.python('client', script)
    assert client.wait(60) == 0, client.output
    record = json.loads(client.output.strip().splitlines()[-1])
    assert record['accepted'] and record['canceling'] == 1 and record['feedback'] >= 1
    assert record['status'] == 5          # action_msgs/GoalStatus CANCELED
    assert record['outcome'] == 2         # Walk.Result CANCELED
    assert record['reason'] == 'canceled: returned home'
    plan.wait_for(r'walk goal \w+ canceled: STOP accepted')


def test_bad_goals_are_rejected_with_the_reason(procs: ProcessGroup) -> None:
    plan = planner(procs)
    goal = send_goal(procs, '{cycles: 1, step_length: 0.5}')
    assert goal.wait(60) == 1
    assert 'Goal was rejected.' in goal.output
    plan.wait_for(r'walk goal rejected: step length η = 0.5 m is beyond the geometric limit')
    goal = send_goal(procs, '{cycles: 1, transition: anchored}')
    assert goal.wait(60) == 1
    plan.wait_for(r"walk goal rejected: transition 'anchored' differs from the planner's 'joint'")
    goal = send_goal(procs, '{cycles: 1, phase_time: 0.01}')
    assert goal.wait(60) == 1
    plan.wait_for(r'walk goal rejected: .*phase time must be ≥')
