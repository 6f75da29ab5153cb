"""
The gait planner node: ``gait/command`` and ``range`` in; ``joint_setpoints``, ``gait/status`` out.

It also serves the action ``walk`` (worm_msgs/action/Walk, :mod:`worm_gait.walk_server`).

Wiring only: parameters (:mod:`worm_gait.planner_params`) → config
(:class:`~worm_gait.config.PlannerConfig`) → the core :class:`~worm_gait.planner.GaitPlanner`,
stepped by node-clock differences (so ``use_sim_time`` works) → messages
(:mod:`worm_gait.planner_messages`). ``start: true`` and the start-up gait's parameters run a
gait at start-up, so a launch file alone runs one. See docs/gait.md.
"""

from __future__ import annotations

from typing import Any, Callable

from worm_common import messages, ros
from worm_common.diagnostics import Diagnostics
from worm_common.node_main import spin_node
from worm_common.parameters import declare, on_change
from worm_common.refusals import RefusalLog
from worm_description.health import Health
from worm_gait.clock import clock_step
from worm_gait.config import PlannerConfig
from worm_gait.errors import GaitError
from worm_gait.health import planner_health
from worm_gait.planner import Action, CommandResult, GaitRequest, PlannerStatus, Setpoint
from worm_gait.planner_messages import command_line, request_of, setpoint_msg, status_msg
from worm_gait.planner_params import config_from, make_planner, PARAMETERS, rebuilds, reconfigure
from worm_gait.walk_server import WalkServer


__all__ = ['PlannerNode', 'main']


class PlannerNode(ros.Node):
    """Plays gaits from ``gait/command`` as ``joint_setpoints``; reports on ``gait/status``."""

    def __init__(self) -> None:
        super().__init__('planner')
        self._config: PlannerConfig = declare(self, PARAMETERS, config_from, 'planner parameters')
        self._planner = make_planner(self._config)
        latched = ros.QoSProfile(depth=1, reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self._setpoint_pub = self.create_publisher(messages.JointState, 'joint_setpoints', 10)
        self._status_pub = self.create_publisher(messages.GaitStatus, 'gait/status', 10)
        self.create_subscription(messages.GaitCommand, 'gait/command', self._on_command, latched)
        self.create_subscription(messages.Range, 'range', self._on_range,
                                 ros.qos_profile_sensor_data)
        self._last_ns: int = self._now_ns()
        self._sent: PlannerStatus | None = None
        self._error = ''
        self._range_refusals = RefusalLog(prefix='')
        self._timer = self.create_timer(1.0 / self._config.rate, self._tick)
        self._status_timer = self.create_timer(1.0 / self._config.status_rate,
                                               self._publish_status)
        self._diagnostics = Diagnostics(self, self._health)
        self._walk = WalkServer(self, lambda: self._planner, lambda: self._config, self._apply)
        on_change(self, PARAMETERS, self._reconfigure)
        c = self._config
        self.get_logger().info(f'planner up: {c.rate:g} Hz, {c.trajectory}, joints '
                               f'{list(c.joint_names)}')
        if c.start:
            self._apply(c.startup_request(), 'start-up parameters')

    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _health(self) -> list[Health]:
        return [planner_health(self._planner.status(), self._error)]

    # --- inputs ---------------------------------------------------------------------------

    def _on_command(self, msg: Any) -> None:
        request = request_of(msg)
        result = self._apply(request, 'gait/command')
        if result.accepted and request.action in (Action.START, Action.STOP):
            self._walk.supersede(f'gait/command {Action(request.action).name}')

    def _apply(self, request: GaitRequest, source: str) -> CommandResult:
        self._advance()     # a new motion starts now, not at the last tick
        result = self._planner.command(request)
        line = command_line(source, request, result)
        if result.accepted:     # one severity per call site: rclpy raises on a change
            self.get_logger().info(line)
        else:
            self.get_logger().warning(line)
        self._publish_status()
        return result

    def _on_range(self, msg: Any) -> None:
        reason = self._planner.update_range(float(msg.range))
        if reason:
            self._range_refusals.warn(self.get_logger(), reason)

    def _reconfigure(self, changes: dict[str, Any]) -> None:
        """Apply run-time parameter changes, or raise to refuse them (config and core kept)."""
        config = reconfigure(self._config, changes)
        planner = self._planner
        if rebuilds(self._config, config, planner.status().state):
            planner = make_planner(config)
        if config.rate != self._config.rate:
            self._timer = self._retime(self._timer, config.rate, self._tick)
        if config.status_rate != self._config.status_rate:
            self._status_timer = self._retime(self._status_timer, config.status_rate,
                                              self._publish_status)
        self._config, self._planner = config, planner

    def _retime(self, timer: Any, rate: float, callback: Callable[[], None]) -> Any:
        self.destroy_timer(timer)
        return self.create_timer(1.0 / rate, callback)

    # --- outputs --------------------------------------------------------------------------

    def _advance(self) -> Setpoint:
        """Step the core by the node-clock time since the last step; the new setpoint."""
        now = self._now_ns()
        step = clock_step(self._last_ns, now)
        if step.warning:
            self.get_logger().warning(step.warning, throttle_duration_sec=2.0)
        self._last_ns = now
        return self._planner.step(step.dt)

    def _tick(self) -> None:
        try:
            setpoint = self._advance()
            self._error = ''
        except GaitError as err:
            self._error = f'planner step failed: {err}'
            self.get_logger().error(self._error, throttle_duration_sec=2.0)
            return
        self._setpoint_pub.publish(setpoint_msg(setpoint, self._last_ns))
        self._walk.update()
        if self._planner.status().milestone() != self._sent:
            self._publish_status()

    def _publish_status(self) -> None:
        status = self._planner.status()
        self._status_pub.publish(status_msg(status, self._now_ns()))
        self._sent = status.milestone()
        self._walk.publish_feedback()


def main(args: list[str] | None = None) -> int:
    """Run the planner node until shut down (``ros2 run worm_gait planner``)."""
    return spin_node(PlannerNode, args)


if __name__ == '__main__':
    main()
