"""
The gait planner node: ``gait/command`` and ``range`` in; ``joint_setpoints``, ``gait/status`` out.

A thin ROS wrapper of :class:`worm_gait.planner.GaitPlanner`: messages become
:class:`~worm_gait.planner_types.GaitRequest` and range readings, the node clock's differences
become the core's ``dt`` (so ``use_sim_time`` works), and the core's setpoints and status become
messages. A start-up command can come from parameters (``start: true`` …), so a launch file alone
runs a gait. See docs/gait.md ("The planner node").
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
import math
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_description.errors import ParameterError
from worm_description.robot import default_robot
from worm_gait.errors import GaitError, GaitParameterError
from worm_gait.planner import GaitPlanner
from worm_gait.planner_types import Action, GaitRequest, PlannerState, PlannerStatus
from worm_gait.trajectory import Profile
from worm_gait.transitions import Transition


__all__ = ['PlannerNode', 'PlannerNodeConfig', 'main', 'make_planner', 'planner_health']

#: Parameters that rebuild the core; they may change only while the planner is IDLE.
_REBUILD = ('joint_names', 'trajectory', 'transition', 'stop_time')
_PROFILES = {'cubic': Profile.CUBIC, 'quintic': Profile.QUINTIC}
_TRANSITIONS = {'joint': Transition.JOINT, 'anchored': Transition.ANCHORED}
_OK, _WARN, _ERROR = 0, 1, 2


@dataclass(frozen=True)
class PlannerNodeConfig:
    """The node's parameters; ``__post_init__`` raises GaitParameterError naming a bad value."""

    rate: float = 50.0
    status_rate: float = 5.0
    joint_names: tuple[str, ...] = default_robot().joint_names
    trajectory: str = 'cubic'
    transition: str = 'joint'
    stop_time: float = 1.0
    start: bool = False
    step_length: float = 0.02
    phase_time: float = 1.0
    cycles: int = 0
    direction: int = 1
    stop_distance: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, 'joint_names', tuple(self.joint_names))
        for name, top in (('rate', 1000.0), ('status_rate', 100.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= top):
                raise GaitParameterError(f'{name} {value} Hz must be in (0, {top:g}]')
        names = self.joint_names
        if not names or not all(isinstance(n, str) and n for n in names) \
                or len(set(names)) != len(names):
            raise GaitParameterError(f'joint_names {list(names)} must be unique non-empty names')
        if self.trajectory not in _PROFILES:
            raise GaitParameterError(
                f'trajectory {self.trajectory!r} must be one of {", ".join(_PROFILES)}')
        if self.transition not in _TRANSITIONS:
            raise GaitParameterError(
                f'transition {self.transition!r} must be one of {", ".join(_TRANSITIONS)}')
        if not (math.isfinite(self.stop_time) and self.stop_time > 0):
            raise GaitParameterError(f'stop_time {self.stop_time} s must be finite and > 0')

    def startup_request(self) -> GaitRequest:
        """The START command the start-up parameters describe (the core validates it)."""
        return GaitRequest(Action.START, self.step_length, self.phase_time, self.cycles,
                           self.direction, self.stop_distance)


_DESCRIPTIONS = {
    'rate': 'joint_setpoints publishing rate [Hz], (0, 1000]',
    'status_rate': 'periodic gait/status rate [Hz] (it is also sent on every change)',
    'joint_names': 'joint names, head end first (one per joint of the robot); IDLE only',
    'trajectory': 'transition polynomial: cubic (thesis eq. 4.49) or quintic; IDLE only',
    'transition': 'joint paths between key poses: joint (thesis, uniform) or anchored '
                  '(footprint-keeping shifts, extension unrolled from the moving end); IDLE only',
    'stop_time': 'least duration of a return home [s]; IDLE only',
    'start': 'start the gait below at start-up (read-only; use gait/command at run time)',
    'step_length': 'start-up gait: step length eta [m] (read-only)',
    'phase_time': 'start-up gait: duration of each transition [s] (read-only)',
    'cycles': 'start-up gait: number of cycles, 0 = until stopped (read-only)',
    'direction': 'start-up gait: 1 head-forward, -1 tail-forward (read-only)',
    'stop_distance': 'start-up gait: halt below this range reading [m], 0 = off (read-only)',
}


def make_planner(config: PlannerNodeConfig) -> GaitPlanner:
    """The core for ``config``; ParameterError if the joint names do not fit the robot."""
    robot = default_robot().with_overrides({'joint_names': list(config.joint_names)})
    return GaitPlanner(robot, _PROFILES[config.trajectory], config.stop_time,
                       _TRANSITIONS[config.transition])


def planner_health(status: PlannerStatus, error: str = '') -> tuple[int, str, dict[str, str]]:
    """Diagnostic level, message and key/values of the planner's state."""
    values = {'state': status.state.name, 'cycle': str(status.cycle), 'phase': status.phase,
              'reason': status.reason}
    if error:
        return _ERROR, error, values
    if status.state is PlannerState.HALTED:
        return _WARN, f'halted: {status.reason}', values
    if status.reason:
        return _WARN, f'last command refused: {status.reason}', values
    return _OK, status.state.name.lower(), values


class PlannerNode(ros.Node):
    """Plays gaits from ``gait/command`` as ``joint_setpoints``; reports on ``gait/status``."""

    def __init__(self) -> None:
        super().__init__('planner')
        self._config = self._declare()
        self._planner = make_planner(self._config)
        latched = ros.QoSProfile(depth=1, reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self._setpoint_pub = self.create_publisher(messages.JointState, 'joint_setpoints', 10)
        self._status_pub = self.create_publisher(messages.GaitStatus, 'gait/status', 10)
        self._diag_pub = self.create_publisher(messages.DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(messages.GaitCommand, 'gait/command', self._on_command, latched)
        self.create_subscription(messages.Range, 'range', self._on_range,
                                 ros.qos_profile_sensor_data)
        self._last = self.get_clock().now()
        self._sent: tuple[Any, ...] | None = None
        self._error = ''
        self._timer = self.create_timer(1.0 / self._config.rate, self._tick)
        self._status_timer = self.create_timer(1.0 / self._config.status_rate,
                                               self._publish_status)
        self.create_timer(1.0, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        c = self._config
        self.get_logger().info(f'planner up: {c.rate:g} Hz, {c.trajectory}, joints '
                               f'{list(c.joint_names)}')
        if c.start:
            self._apply(c.startup_request(), 'start-up parameters')

    def _declare(self) -> PlannerNodeConfig:
        values = {}
        for f in fields(PlannerNodeConfig):
            default = getattr(PlannerNodeConfig, f.name)
            read_only = f.name in ('start', 'step_length', 'phase_time', 'cycles', 'direction',
                                   'stop_distance')
            descriptor = ros.ParameterDescriptor(description=_DESCRIPTIONS[f.name],
                                                 read_only=read_only)
            value = list(default) if isinstance(default, tuple) else default
            values[f.name] = self.declare_parameter(f.name, value, descriptor).value
        return PlannerNodeConfig(**values)

    # --- inputs ---------------------------------------------------------------------------

    def _on_command(self, msg: Any) -> None:
        request = GaitRequest(int(msg.action), float(msg.step_length), float(msg.phase_time),
                              int(msg.cycles), int(msg.direction), float(msg.stop_distance))
        self._apply(request, 'gait/command')

    def _apply(self, request: GaitRequest, source: str) -> None:
        self._advance()     # a new motion starts now, not at the last tick
        result = self._planner.command(request)
        try:
            action = Action(request.action).name
        except ValueError:
            action = f'action {request.action}'
        if result.accepted:
            note = f' ({result.note})' if result.note else ''
            self.get_logger().info(f'{source}: {action} accepted{note}')
        else:
            self.get_logger().warning(f'{source}: {action} refused: {result.reason}')
        self._publish_status()

    def _on_range(self, msg: Any) -> None:
        distance = float(msg.range)
        if distance == -math.inf:       # REP 117: detected, but too close to measure
            distance = 0.0
        if math.isnan(distance) or distance < 0:
            self.get_logger().warning(f'range reading {distance} m ignored (NaN or negative)',
                                      throttle_duration_sec=2.0)
            return
        self._planner.update_range(distance)    # +inf: nothing in range, clear

    def _on_set_parameters(self, params: list[Any]) -> Any:
        changes = {p.name: p.value for p in params
                   if p.name in PlannerNodeConfig.__dataclass_fields__}
        try:
            config = replace(self._config, **changes)
            rebuild = [n for n in _REBUILD if getattr(config, n) != getattr(self._config, n)]
            state = self._planner.status().state
            if rebuild and state is not PlannerState.IDLE:
                raise GaitParameterError(f'{", ".join(rebuild)} can change only while the '
                                         f'planner is IDLE; it is {state.name}')
            planner = make_planner(config) if rebuild else self._planner
        except (GaitParameterError, ParameterError, TypeError) as err:
            self.get_logger().warning(f'parameter update refused: {err}')
            return ros.SetParametersResult(successful=False, reason=str(err))
        if config.rate != self._config.rate:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / config.rate, self._tick)
        if config.status_rate != self._config.status_rate:
            self.destroy_timer(self._status_timer)
            self._status_timer = self.create_timer(1.0 / config.status_rate,
                                                   self._publish_status)
        self._config, self._planner = config, planner
        return ros.SetParametersResult(successful=True)

    # --- outputs --------------------------------------------------------------------------

    def _advance(self) -> Any:
        """Step the core by the node-clock time since the last step; the new setpoint."""
        now = self.get_clock().now()
        dt = (now - self._last).nanoseconds * 1e-9
        if self._last.nanoseconds == 0:     # sim time before the first /clock: no elapsed time
            dt = 0.0
        elif dt < 0:
            self.get_logger().warning(f'clock jumped back by {-dt:.3f} s; planner not advanced',
                                      throttle_duration_sec=2.0)
            dt = 0.0
        self._last = now
        return self._planner.step(dt)

    def _tick(self) -> None:
        try:
            setpoint = self._advance()
            self._error = ''
        except GaitError as err:
            self._error = f'planner step failed: {err}'
            self.get_logger().error(self._error, throttle_duration_sec=2.0)
            return
        msg = messages.JointState(name=list(setpoint.names), position=list(setpoint.positions),
                                  velocity=list(setpoint.velocities))
        msg.header.stamp = self._last.to_msg()
        self._setpoint_pub.publish(msg)
        status = self._planner.status()
        if self._key(status) != self._sent:
            self._publish_status()

    @staticmethod
    def _key(status: PlannerStatus) -> tuple[Any, ...]:
        return (status.state, status.cycle, status.cycles_requested, status.phase,
                status.hump_angle, status.step_length, status.reason)

    def _publish_status(self) -> None:
        status = self._planner.status()
        msg = messages.GaitStatus(
            state=int(status.state), cycle=status.cycle, cycles_requested=status.cycles_requested,
            phase=status.phase, phase_progress=float(status.phase_progress),
            hump_angle=float(status.hump_angle), step_length=float(status.step_length),
            reason=status.reason)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._status_pub.publish(msg)
        self._sent = self._key(status)

    def _publish_diagnostics(self) -> None:
        level, text, values = planner_health(self._planner.status(), self._error)
        status = messages.DiagnosticStatus(
            level=messages.diagnostic_level(level), name=f'{self.get_name()}: gait planner',
            message=text, hardware_id='worm_gait',
            values=[messages.KeyValue(key=k, value=v) for k, v in values.items()])
        array = messages.DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diag_pub.publish(array)


def main(args=None):
    """Run the planner node until shut down."""
    return spin_node(PlannerNode, args)


if __name__ == '__main__':
    main()
