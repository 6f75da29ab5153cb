"""
The joint controller node: ``joint_setpoints`` + ``joint_states`` in, ``joint_commands`` out.

A thin layer over ``worm_control.controller.Controller``: parameters → ``ControllerConfig``,
messages → ``set_setpoint`` / ``set_measurement`` (at their header stamps, or the receive time),
a timer at ``rate`` → ``update(now)`` with ``dt`` from node-clock differences. Publishes
``joint_commands`` (positions in servo mode, efforts in torque mode, robot joint order),
``controller/state`` (worm_msgs/ControllerState) and its health on ``/diagnostics``. Nothing is
published on ``joint_commands`` until every joint has a setpoint and a measurement; a stale
measurement holds the last command (``stale`` in ``controller/state``). Bad messages and bad
parameter updates are refused with the reason; the node keeps its previous state.
"""

from __future__ import annotations

import math
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_control.config import ControllerConfig
from worm_control.controller import Controller, ControlOutput
from worm_control.errors import ConfigError, ControlError, InputError
from worm_description.robot import default_robot


__all__ = ['ControllerNode', 'main', 'PARAMETERS']

_DEFAULTS = ControllerConfig.create()
_GAIN = 'scalar (every joint) or one value per joint'
#: name → (default, description, config field); descriptors are built in _declare().
PARAMETERS: dict[str, tuple[Any, str, str]] = {
    'law': (_DEFAULTS.law, 'control law: pd, pid, fpid or smc', 'law'),
    'mode': (_DEFAULTS.mode, 'servo (position targets θd + u) or torque (efforts, sim)', 'mode'),
    'rate': (1.0 / _DEFAULTS.period, 'control and joint_commands rate [Hz]', 'period'),
    'kp': (_DEFAULTS.kp[0], f'proportional gain K_p, {_GAIN}', 'kp'),
    'kd': (_DEFAULTS.kd[0], f'derivative gain K_d (K_v of PD), {_GAIN}', 'kd'),
    'ki': (_DEFAULTS.ki[0], f'integral gain K_i (pid, fpid), {_GAIN}', 'ki'),
    'lam': (_DEFAULTS.lam[0], f'fpid integral order λ, {_GAIN}', 'lam'),
    'mu': (_DEFAULTS.mu[0], f'fpid derivative order μ, {_GAIN}', 'mu'),
    'beta': (_DEFAULTS.beta[0], f'smc sliding-surface slope β [1/s], {_GAIN}', 'beta'),
    'ks': (_DEFAULTS.ks[0], f'smc switching gain K_s, {_GAIN}', 'ks'),
    'boundary': (_DEFAULTS.boundary, 'smc boundary layer ξ (0 = sign)', 'boundary'),
    'memory': (_DEFAULTS.memory, 'fpid Grünwald–Letnikov memory [samples]', 'memory'),
    'output_limit': (0.0, f'|u| limit [rad or N·m], {_GAIN}; 0 = none', 'output_limit'),
    'integral_limit': (0.0, f'|integral term| limit (pid, fpid), {_GAIN}; 0 = none',
                       'integral_limit'),
    'stale_timeout': (_DEFAULTS.stale_timeout,
                      'joint_states older than this [s] hold the last command', 'stale_timeout'),
    'use_model': (_DEFAULTS.use_model, 'smc in torque mode uses the chain model for τ_eq',
                  'use_model'),
}
_DYNAMIC = ('kp', 'kd', 'ki', 'lam', 'mu', 'beta', 'ks', 'output_limit', 'integral_limit')
#: Header stamps older than this against the node clock are not trusted [s].
_STAMP_TRUST = 1.0
_REASONS_LOGGED = 32


def config_value(name: str, value: Any) -> tuple[str, Any]:
    """The (config field, value) of parameter ``name``; ConfigError if it cannot convert."""
    field = PARAMETERS[name][2]
    if isinstance(value, (list, tuple)) or type(value).__name__ == 'array':
        value = [float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                 for v in value]
    if name == 'rate':
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigError(f'rate {value!r} must be a finite number > 0 [Hz]')
        return field, 1.0 / value
    if name in ('output_limit', 'integral_limit') and value in (0, 0.0, []):
        return field, None
    return field, value


def _joint_state(names: tuple[str, ...], stamp: Any) -> Any:
    msg = messages.JointState(name=list(names))
    msg.header.stamp = stamp
    return msg


class ControllerNode(ros.Node):
    """Runs one control law over the robot's joints; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('controller')
        self._declare()
        robot = default_robot()
        names = tuple(self.get_parameter('joint_names').value)
        try:
            if names != robot.joint_names:
                robot = robot.with_overrides({'joint_names': names})
            changes = dict(config_value(n, self.get_parameter(n).value) for n in PARAMETERS)
            self._controller = Controller(ControllerConfig.create(robot, **changes), robot)
        except (ConfigError, ValueError, TypeError) as err:
            self.get_logger().fatal(f'invalid controller parameters: {err}')
            raise
        self._names = self._controller.config.joint_names
        self._refused = {'joint_setpoints': 0, 'joint_states': 0}
        self._reasons: set[str] = set()
        self._status = (0, 'starting')
        self._waiting_said = False
        self._last_now: float | None = None
        self._last_diag = -math.inf
        self._commands = self.create_publisher(messages.JointState, 'joint_commands', 10)
        self._state = self.create_publisher(messages.ControllerState, 'controller/state', 10)
        self._diagnostics = self.create_publisher(messages.DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(messages.JointState, 'joint_setpoints', self._on_setpoint, 10)
        self.create_subscription(messages.JointState, 'joint_states', self._on_measurement, 10)
        self._timer = self.create_timer(self._controller.config.period, self._tick)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        c = self._controller.config
        self.get_logger().info(
            f'controller up: law {c.law}, mode {c.mode}, {1.0 / c.period:g} Hz, joints '
            f'{", ".join(self._names)}; publishing {self._commands.topic_name}')

    @property
    def config(self) -> ControllerConfig:
        """The controller's current configuration."""
        return self._controller.config

    def _declare(self) -> None:
        for name, (default, description, _) in PARAMETERS.items():
            descriptor = ros.ParameterDescriptor(description=description,
                                                 dynamic_typing=name in _DYNAMIC)
            if name == 'rate':
                descriptor.floating_point_range = [
                    ros.FloatingPointRange(from_value=0.1, to_value=1000.0, step=0.0)]
            self.declare_parameter(name, default, descriptor)
        self.declare_parameter('joint_names', list(default_robot().joint_names),
                               ros.ParameterDescriptor(
                                   description='joint names in robot order (head first)',
                                   read_only=True))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_setpoint(self, msg: Any) -> None:
        self._accept('joint_setpoints', msg, self._controller.set_setpoint)

    def _on_measurement(self, msg: Any) -> None:
        self._accept('joint_states', msg, self._controller.set_measurement)

    def _stamp(self, msg: Any) -> float:
        """The message's header stamp (when its data was sampled), else the receive time.

        A stamp ahead of the node clock, or far behind it, comes from another clock (a sim
        publishing its own time to a wall-clock node): the receive time is used instead.
        """
        now = self._now()
        stamped = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        return stamped if now - _STAMP_TRUST < stamped <= now + 1e-3 else now

    def _accept(self, topic: str, msg: Any, setter: Any) -> None:
        try:
            setter(list(msg.name), list(msg.position), list(msg.velocity),
                   stamp=self._stamp(msg))
        except InputError as err:
            self._refuse(topic, err)

    def _refuse(self, topic: str, err: InputError) -> None:
        self._refused[topic] += 1
        reason, count = str(err), self._refused[topic]
        if reason not in self._reasons and len(self._reasons) < _REASONS_LOGGED:
            self._reasons.add(reason)
            self.get_logger().warning(f'refused a {topic} message: {reason}')
        else:
            self.get_logger().warning(f'refused a {topic} message: {reason} '
                                      f'({count} refused so far)', throttle_duration_sec=2.0)

    def _on_set_parameters(self, params: list[Any]) -> Any:
        changes, rate = {}, None
        try:
            for p in params:
                if p.name in PARAMETERS:
                    field, value = config_value(p.name, p.value)
                    changes[field] = value
                    rate = p.value if p.name == 'rate' else rate
        except (ConfigError, TypeError, ValueError) as err:
            ok, reason = False, str(err)
        else:
            ok, reason = self._controller.reconfigure(changes) if changes else (True, '')
        if not ok:
            self.get_logger().warning(f'parameter update refused, config kept: {reason}')
            return ros.SetParametersResult(successful=False, reason=reason)
        if rate is not None:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / rate, self._tick)
        if changes:
            self.get_logger().info(f'reconfigured: {", ".join(p.name for p in params)}')
        return ros.SetParametersResult(successful=True, reason='')

    def _tick(self) -> None:
        clock_now = self.get_clock().now()
        now = clock_now.nanoseconds * 1e-9
        if self._last_now is not None and now < self._last_now:
            self.get_logger().warning(f'clock jumped back by {self._last_now - now:.3f} s; '
                                      'controller reset, waiting for new inputs')
            self._controller.reset()
        self._last_now = now
        try:
            out = self._controller.update(now)
        except ControlError as err:
            self._status = (2, f'control step failed: {err}')
            self.get_logger().error(self._status[1], throttle_duration_sec=2.0)
        else:
            self._publish(out, clock_now.to_msg())
        if now - self._last_diag >= 1.0:
            self._last_diag = now
            self._publish_diagnostics()

    def _publish(self, out: ControlOutput, stamp: Any) -> None:
        if out.command is None:
            self._status = (1, f'waiting: {out.reason}')
            if not self._waiting_said:
                self._waiting_said = True
                self.get_logger().info(f'no joint_commands until every joint has a setpoint '
                                       f'and a measurement ({out.reason})')
            return
        if out.stale:
            self._status = (1, out.reason)
            self.get_logger().warning(out.reason, throttle_duration_sec=2.0)
        elif out.ready:
            self._status = (0, 'running')
        command = [float(v) for v in out.command]
        msg = _joint_state(self._names, stamp)
        if self._controller.config.mode == 'servo':
            msg.position = command
        else:
            msg.effort = command
        self._commands.publish(msg)
        self._state.publish(self._state_msg(out, command, stamp))

    def _state_msg(self, out: ControlOutput, command: list[float], stamp: Any) -> Any:
        msg = messages.ControllerState(law=out.law, mode=out.mode, name=list(self._names),
                                       stale=bool(out.stale), output=command)
        msg.header.stamp = stamp
        # The law's own error: the setpoint carried to the measurement's stamp, minus it.
        for field, values in (('desired', out.desired), ('measured', out.measured),
                              ('error', out.error)):
            setattr(msg, field, [] if values is None else [float(v) for v in values])
        msg.components = [messages.ControlComponent(name=k, values=[float(x) for x in v])
                          for k, v in out.components.items()]
        return msg

    def _publish_diagnostics(self) -> None:
        level, message = self._status
        c = self._controller.config
        values = {'law': c.law, 'mode': c.mode, 'rate [Hz]': f'{1.0 / c.period:g}',
                  'refused setpoints': str(self._refused['joint_setpoints']),
                  'refused states': str(self._refused['joint_states'])}
        status = messages.DiagnosticStatus(
            name=f'{self.get_name()}: joint control', hardware_id=self.get_fully_qualified_name(),
            message=message,
            values=[messages.KeyValue(key=k, value=v) for k, v in values.items()])
        status.level = messages.diagnostic_level(level)
        array = messages.DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(array)


def main(args=None):
    """Run the controller node until shutdown (``ros2 run worm_control controller``)."""
    return spin_node(ControllerNode, args)
