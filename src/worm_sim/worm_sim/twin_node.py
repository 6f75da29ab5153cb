"""
The ``twin`` node: the PyBullet twin as a ROS node, in mode ``sim``, ``shadow`` or ``twin``.

A thin wrapper of :class:`worm_sim.twin.TwinCore` (see docs/sim.md, "The twin node"):

- ``sim``: ``joint_commands`` in; ``joint_states``, ``range``, ``odom`` out.
- ``shadow``: the hardware's ``joint_states`` in (the sim joints follow them); ``odom``,
  ``range`` and, for inspection, ``twin/joint_states`` out.
- ``twin``: ``joint_commands`` and the hardware's ``joint_states`` in; ``twin/joint_states``,
  ``twin/odom``, ``range`` and ``twin/divergence`` out.

Every mode publishes ``odom → base_link`` on ``/tf`` and health on ``/diagnostics``. One timer at
``publish_rate`` advances the core by the physics steps due on the node clock (real time), or by
one publish period per tick as fast as possible (``real_time: false``, publishing ``/clock``).
"""

from __future__ import annotations

import time
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_common.refusals import RefusalLog
from worm_description.health import Level
from worm_sim.config import ControlKind, TwinMode
from worm_sim.divergence import divergence_health
from worm_sim.errors import CommandError, SimConfigError, SimError
from worm_sim.twin import TwinCore, TwinOutput
from worm_sim.twin_loop import loop_health, Pace, pace, TickLoop
from worm_sim.twin_msgs import (
    clock_msg,
    diagnostic_array,
    divergence_msg,
    joint_state_msg,
    joint_vector,
    odometry_msg,
    range_msg,
    tf_msg,
)
from worm_sim.twin_params import build, PARAMETERS, rebuild, RUNTIME, topic_names


__all__ = ['TwinNode', 'main']

#: As fast as possible, the tick timer's period on the steady clock [s] (never the limit).
FAST_PERIOD = 1e-4


class TwinNode(ros.Node):
    """The digital twin: physics stepped by a timer, messages in and out per mode."""

    def __init__(self) -> None:
        super().__init__('twin')
        self._steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
        self._values = {p.name: self.declare_parameter(p.name, p.default, ros.ParameterDescriptor(
            description=p.description, read_only=not p.runtime, dynamic_typing=p.dynamic)).value
            for p in PARAMETERS}
        try:
            self._settings, config, robot = build(self._values)
            s = self._settings
            self._loop = TickLoop(config.physics_rate, s.publish_rate, s.real_time,
                                  s.max_catch_up)
            self._core = TwinCore(config, robot)
        except SimError as err:
            self.get_logger().fatal(f'twin cannot start: {err}')
            raise
        self._names = list(s.joint_names)
        self._refused, self._last_refusal, self._error = 0, '', ''
        self._refusal_log = RefusalLog(prefix='refused: ')
        self._last_report: Any = None
        self._pace = Pace()
        self._make_io()
        self._tick_timer = self._make_tick_timer()
        self._diag_timer = self.create_timer(1.0 / s.diagnostics_rate, self._publish_diagnostics,
                                             clock=self._steady)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(self._summary())

    def _summary(self) -> str:
        c, s, w = self._core.config, self._settings, self._core.world
        pace = 'real time' if s.real_time else 'as fast as possible, publishing /clock'
        return (f'twin up: mode {c.mode.value}, control {c.control.value}, surface {c.surface} '
                f'(ground mu {w.ground_mu:g}), {len(c.scene.obstacles)} obstacle(s), physics '
                f'{c.physics_rate:g} Hz x {c.solver_iterations} iterations (residual '
                f'{c.solver_residual_threshold:g}), publish '
                f'{s.publish_rate:g} Hz, {pace}')

    def _make_io(self) -> None:
        mode, s = self._core.mode, self._settings
        topics = topic_names(mode)
        self._joint_pub = self.create_publisher(messages.JointState, topics['joints'], 10)
        self._odom_pub = self.create_publisher(messages.Odometry, topics['odom'], 10)
        self._range_pub = self.create_publisher(messages.Range, 'range',
                                                ros.qos_profile_sensor_data)
        self._diag_pub = self.create_publisher(messages.DiagnosticArray, '/diagnostics', 10)
        self._tf_pub = (self.create_publisher(messages.TFMessage, '/tf', ros.QoSProfile(depth=100))
                        if s.publish_tf else None)
        self._clock_pub = (None if s.real_time
                           else self.create_publisher(messages.Clock, '/clock', 10))
        self._divergence_pub = (self.create_publisher(messages.TwinDivergence, 'twin/divergence',
                                                      10) if mode is TwinMode.TWIN else None)
        if mode in (TwinMode.SIM, TwinMode.TWIN):
            self.create_subscription(messages.JointState, 'joint_commands', self._on_commands, 10)
        if mode in (TwinMode.SHADOW, TwinMode.TWIN):
            self.create_subscription(messages.JointState, 'joint_states', self._on_measured, 10)

    def _make_tick_timer(self) -> Any:
        if self._settings.real_time:
            return self.create_timer(self._loop.period, self._tick)
        return self.create_timer(FAST_PERIOD, self._tick, clock=self._steady)

    # --- inputs ---------------------------------------------------------------------------

    def _refuse(self, reason: str) -> None:
        self._refused += 1
        self._last_refusal = reason
        # Per reason: a throttle per call site let one topic's refusals hide another's.
        line = self._refusal_log.note(reason, time.monotonic())
        if line is not None:
            self.get_logger().warning(line)

    def _on_commands(self, msg: Any) -> None:
        servo = self._core.config.control is ControlKind.SERVO
        try:
            if servo:
                q = joint_vector(msg.name, msg.position, self._names, 'joint_commands position')
                # Acts from the physics step of its arrival, not from the last tick.
                now = self.get_clock().now().nanoseconds * 1e-9
                self._core.command(positions=q, stamp=self._loop.sim_time_at(now))
            else:
                tau = joint_vector(msg.name, msg.effort, self._names, 'joint_commands effort')
                self._core.command(efforts=tau)
        except CommandError as err:
            self._refuse(str(err))

    def _on_measured(self, msg: Any) -> None:
        try:
            q = joint_vector(msg.name, msg.position, self._names, 'joint_states position')
            if self._core.mode is TwinMode.TWIN:
                self._core.measure(q)
                return
            v = (joint_vector(msg.name, msg.velocity, self._names, 'joint_states velocity')
                 if len(msg.velocity) else None)
            self._core.follow(q, v)
        except CommandError as err:
            self._refuse(str(err))

    def _on_set_parameters(self, params: list[Any]) -> Any:
        changes = {p.name: p.value for p in params if p.name in RUNTIME}
        if not changes:
            return ros.SetParametersResult(successful=True)
        values = {**self._values, **changes}
        try:
            settings, _, _ = build(values)
            config = rebuild(self._core.config, changes)
            if settings.publish_rate > config.physics_rate:
                raise SimConfigError(f'publish_rate {settings.publish_rate} Hz must not exceed '
                                     f'physics_rate {config.physics_rate} Hz')
        except SimConfigError as err:
            self.get_logger().warning(f'parameter update refused: {err}')
            return ros.SetParametersResult(successful=False, reason=str(err))
        self._apply(settings, config)
        self._values = values
        return ros.SetParametersResult(successful=True)

    def _apply(self, settings: Any, config: Any) -> None:
        old = self._settings
        self._core.config = config
        self._core.divergence.window = config.divergence_window
        self._core.divergence.threshold = config.divergence_threshold
        self._loop.retime(settings.publish_rate, settings.max_catch_up)
        self._settings = settings
        if settings.publish_rate != old.publish_rate and settings.real_time:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = self._make_tick_timer()
        if settings.diagnostics_rate != old.diagnostics_rate:
            self.destroy_timer(self._diag_timer)
            self._diag_timer = self.create_timer(1.0 / settings.diagnostics_rate,
                                                 self._publish_diagnostics, clock=self._steady)

    # --- the loop and outputs -------------------------------------------------------------

    def _tick(self) -> None:
        start = time.perf_counter()
        now = self.get_clock().now()
        steps = self._loop.steps_due(now.nanoseconds * 1e-9)
        if steps == 0:
            return
        try:
            out = self._core.advance(steps / self._loop.rate)
            self._error = ''
        except SimError as err:
            self._error = f'physics step failed: {err}'
            self.get_logger().error(self._error, throttle_duration_sec=2.0)
            return
        if self._settings.real_time:
            stamp = now.to_msg()
        else:
            stamp = ros.Time(nanoseconds=round(out.stamp * 1e9)).to_msg()
            assert self._clock_pub is not None
            self._clock_pub.publish(clock_msg(stamp))
        self._publish(out, stamp)
        self._loop.done(steps, time.perf_counter() - start)

    def _publish(self, out: TwinOutput, stamp: Any) -> None:
        self._joint_pub.publish(joint_state_msg(self._names, out.joints, stamp))
        self._odom_pub.publish(odometry_msg(out.odometry, stamp))
        if self._tf_pub is not None:
            self._tf_pub.publish(tf_msg(out.odometry, stamp))
        if out.range is not None:
            self._range_pub.publish(range_msg(out.range, stamp))
        report = out.divergence
        if self._divergence_pub is not None and report is not None \
                and report is not self._last_report:
            self._last_report = report
            self._divergence_pub.publish(divergence_msg(
                self._names, report, self._core.config.divergence_window, stamp, self._pace))

    def _divergence_status(self) -> tuple[int, str, str, dict[str, str]]:
        c, core = self._core.config, self._core
        report = core.divergence.report()
        age = core.time - report.stamp
        level, text, values = divergence_health(report.rms_all, report.max_all,
                                                c.divergence_threshold, report.samples)
        if report.samples and age > c.divergence_window:
            level, text = Level.STALE, f'no measured joint_states for {age:.1f} s'
        elif not self._pace.keeping_time:
            level, text = Level.WARN, ('the twin is behind real time (real-time factor '
                                                 f'{self._pace.real_time_factor:.2f}): no valid '
                                                 'comparison')
        values = {**values, 'lag_s': f'{report.lag:.3f}', 'window_s': f'{c.divergence_window:g}'}
        return int(level), f'{self.get_name()}: divergence', text, values

    def _publish_diagnostics(self) -> None:
        c, s = self._core.config, self._settings
        stats = self._loop.window()
        self._pace = pace(stats, s.real_time)
        level, text, values = loop_health(stats, s.real_time, self._refused,
                                          self._last_refusal, self._error)
        values = {'mode': c.mode.value, 'physics_rate_hz': f'{c.physics_rate:g}',
                  'solver_iterations': str(c.solver_iterations), **values}
        statuses = [(int(level), f'{self.get_name()}: simulation', text, values)]
        if c.mode is TwinMode.TWIN:
            statuses.append(self._divergence_status())
        self._refused, self._last_refusal = 0, ''
        self._diag_pub.publish(diagnostic_array(self.get_clock().now().to_msg(), statuses))

    def destroy_node(self) -> None:
        """Release the physics, then the node's entities."""
        core = getattr(self, '_core', None)
        if core is not None:
            core.close()
            self._core = None  # type: ignore[assignment]
        super().destroy_node()


def main(args=None):
    """Run the twin node until shut down; 1 if its parameters are refused."""
    return spin_node(TwinNode, args, (SimError,))


if __name__ == '__main__':
    raise SystemExit(main())
