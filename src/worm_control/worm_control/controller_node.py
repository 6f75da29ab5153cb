"""
The joint controller node: ``joint_setpoints`` + ``joint_states`` in, ``joint_commands`` out.

A thin layer over ``worm_control.controller.Controller``: parameters (``controller_params``) →
config (``ControllerConfig``) → the controller, messages → ``set_setpoint`` / ``set_measurement``
(at their header stamps, or the receive time: ``controller.trusted_stamp``), a timer at ``rate``
→ ``update(now)`` with ``dt`` from node-clock differences → messages (``controller_messages``).
``joint_trajectory`` (trajectory_msgs/JointTrajectory) → ``set_trajectory``: while it runs it
supplies the setpoints of its joints (docs/interfaces.md). Publishes ``joint_commands``
(positions in servo mode, efforts in torque mode, robot joint order), ``controller/state``
(worm_msgs/ControllerState) and its health on ``/diagnostics`` (``worm_control.health``).
Nothing is published on ``joint_commands`` until every joint has a setpoint and a measurement;
a stale measurement holds the last command. Bad messages and bad parameter updates are refused
with the reason; the node keeps its previous state.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from worm_common import messages, ros
from worm_common.diagnostics import Diagnostics
from worm_common.node_main import spin_node
from worm_common.parameters import declare, on_change
from worm_common.refusals import RefusalLog
from worm_common.stamps import stamp_ns
from worm_control import health
from worm_control.config import ControllerConfig
from worm_control.controller import trusted_stamp
from worm_control.controller_messages import command_msg, state_msg, trajectory_from_msg
from worm_control.controller_params import config_from, make_controller, PARAMETERS, reconfigure
from worm_control.errors import ControlError, InputError
from worm_description.health import Health


__all__ = ['ControllerNode', 'main']

Setter = Callable[..., None]


class ControllerNode(ros.Node):
    """Runs one control law over the robot's joints; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('controller')
        self._origin_ns: int = self.get_clock().now().nanoseconds
        config = declare(self, PARAMETERS, config_from, 'controller parameters')
        self._controller = make_controller(config)
        self._refusals = {topic: RefusalLog(prefix=f'refused a {topic} message: ')
                          for topic in ('joint_setpoints', 'joint_states', 'joint_trajectory')}
        self._status = health.STARTING
        self._waiting_said = False
        self._commands = self.create_publisher(messages.JointState, 'joint_commands', 10)
        self._state = self.create_publisher(messages.ControllerState, 'controller/state', 10)
        self._diagnostics = Diagnostics(self, self._health)
        self.create_subscription(messages.JointState, 'joint_setpoints', self._on_setpoint, 10)
        self.create_subscription(messages.JointState, 'joint_states', self._on_measurement, 10)
        self.create_subscription(messages.JointTrajectory, 'joint_trajectory', self._on_plan, 10)
        self._timer = self.create_timer(self.config.period, self._tick)
        on_change(self, PARAMETERS, self._reconfigure)
        c = self.config
        self.get_logger().info(
            f'controller up: law {c.law}, mode {c.mode}, {1.0 / c.period:g} Hz, joints '
            f'{", ".join(c.joint_names)}; publishing {self._commands.topic_name}')

    @property
    def config(self) -> ControllerConfig:
        """The controller's current configuration."""
        return self._controller.config

    def _on_setpoint(self, msg: Any) -> None:
        self._accept('joint_setpoints', msg, self._controller.set_setpoint)

    def _on_measurement(self, msg: Any) -> None:
        self._accept('joint_states', msg, self._controller.set_measurement)

    def _on_plan(self, msg: Any) -> None:
        names, points, stamped = trajectory_from_msg(msg)
        now = self._seconds(self.get_clock().now().nanoseconds)
        start = self._seconds(stamped) if stamped else now        # stamp 0: start now
        try:
            plan = self._controller.set_trajectory(names, points, start, now)
        except InputError as err:
            self._refusals['joint_trajectory'].warn(self.get_logger(), str(err))
            return
        self.get_logger().info(f'joint_trajectory: {len(points)} point(s) for '
                               f'{", ".join(plan.names)} from {plan.start - now:+.3f} s to '
                               f'{plan.end - now:+.3f} s')

    def _seconds(self, ns: int) -> float:
        """Node-clock nanoseconds as the core's seconds: since the node started (exact dt).

        Float seconds since 1970 resolve only 0.24 us, which showed in the integral.
        """
        return (ns - self._origin_ns) * 1e-9

    def _accept(self, topic: str, msg: Any, setter: Setter) -> None:
        now = self._seconds(self.get_clock().now().nanoseconds)
        stamped = stamp_ns(msg.header.stamp)
        stamp = self._seconds(stamped) if stamped else 0.0     # 0: not stamped
        try:
            setter(list(msg.name), list(msg.position), list(msg.velocity),
                   stamp=trusted_stamp(stamp, now))
        except InputError as err:
            self._refusals[topic].warn(self.get_logger(), str(err))

    def _reconfigure(self, changes: dict[str, Any]) -> None:
        """Apply run-time parameter changes, or raise ConfigError to refuse them (config kept)."""
        self._controller.reconfigure(reconfigure(self.config, changes))
        if 'rate' in changes:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(self.config.period, self._tick)
        self.get_logger().info(f'reconfigured: {", ".join(changes)}')

    def _tick(self) -> None:
        ns = self.get_clock().now().nanoseconds
        now = self._seconds(ns)
        reset = self._controller.observe_clock(now)
        if reset is not None:
            self.get_logger().warning(reset)
        try:
            out = self._controller.update(now)
        except ControlError as err:
            self._status = health.failed_status(err)
            self.get_logger().error(self._status.message, throttle_duration_sec=2.0)
            return
        self._status = health.status_after(out, self._status)
        if out.command is None:
            if not self._waiting_said:
                self._waiting_said = True
                self.get_logger().info(f'no joint_commands until every joint has a setpoint '
                                       f'and a measurement ({out.reason})')
            return
        if out.stale:
            self.get_logger().warning(out.reason, throttle_duration_sec=2.0)
        self._commands.publish(command_msg(out, ns))
        self._state.publish(state_msg(out, ns))

    def _health(self) -> Sequence[Health]:
        setpoints, states, trajectories = (self._refusals[t].count for t in self._refusals)
        c, now = self._controller, self._seconds(self.get_clock().now().nanoseconds)
        return [health.control_health(
            self._status, self.config, setpoints, states, self.get_fully_qualified_name(),
            trajectories, health.trajectory_state(c.trajectory, c.pending_trajectory, now))]


def main(args: list[str] | None = None) -> int:
    """Run the controller node until shutdown (``ros2 run worm_control controller``)."""
    return spin_node(ControllerNode, args)
