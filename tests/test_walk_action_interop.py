"""``walk`` across runtimes: a planner on one, ``worm action`` on the other, both ways.

The action's topics (status, feedback) cross DDS vendors, its services do not (Fast DDS carries
a request's id out of band): ``worm action info`` sees the server across, and ``send_goal``
reads the server's vendor and sends the goal on the runtime that speaks it (docs/actions.md).
"""

from __future__ import annotations

import pytest

from tests.support import ProcessGroup


pytest.importorskip('rclpy')

BOTH_WAYS = [('dds', 'rclpy'), ('rclpy', 'dds')]


@pytest.mark.parametrize(('server', 'client'), BOTH_WAYS)
def test_goal_and_info_across_runtimes(procs: ProcessGroup, server: str, client: str) -> None:
    plan = procs.worm('planner', 'run', 'worm_gait', 'planner', '--ros-args', '-r',
                      '__ns:=/worm', '-p', 'phase_time:=0.3', WORM_RUNTIME=server)
    plan.wait_for('planner up')
    info = procs.worm('info', 'action', 'info', '/worm/walk', '-t', WORM_RUNTIME=client)
    assert info.wait(30) == 0, info.output
    # The owner's name comes with ros_discovery_info, which the dds side may not have yet.
    assert 'Action servers: 1\n' in info.output
    assert '[worm_msgs/action/Walk]' in info.output
    goal = procs.worm('goal', 'action', 'send_goal', '/worm/walk', 'worm_msgs/action/Walk',
                      '{cycles: 1}', '--feedback', '--timeout', '40', WORM_RUNTIME=client)
    assert goal.wait(60) == 0, goal.output
    vendor = 'Cyclone DDS' if server == 'dds' else 'Fast DDS'
    assert f'action /worm/walk is served on {vendor}: sending the goal on the {server}' \
        in goal.output
    assert 'Feedback:' in goal.output
    assert goal.output.rstrip().endswith('Goal finished with status: SUCCEEDED')
