"""
The ``twin`` node: :class:`worm_sim.twin.TwinCore` as a ROS node (docs/sim.md, "The twin node").

Modes ``sim`` (joint_commands in, joint_states out), ``shadow`` (the hardware's joint_states in,
followed) and ``twin`` (both in, ``twin/divergence`` out); ``odom``, ``range``, ``/tf`` and
``/diagnostics`` in each. A timer advances the core by the physics steps due on the node clock,
or as fast as possible (``real_time: false``) one publish period per tick, publishing ``/clock``.
Every ``twin/divergence`` carries the loop's pace as of its tick; ``/diagnostics`` reads the
loop's own window and the noted refusals, and reading them changes nothing.
"""

from __future__ import annotations

import time
from typing import Any

from worm_common import messages, ros
from worm_common.diagnostics import Diagnostics
from worm_common.node_main import spin_node
from worm_common.parameters import declare, on_change
from worm_common.refusals import RefusalLog
from worm_description.health import Health
from worm_sim.config import TwinMode
from worm_sim.errors import CommandError, SimError
from worm_sim.health import TwinStatus
from worm_sim.twin import TwinCore
from worm_sim.twin_loop import TickLoop
from worm_sim.twin_messages import command_vectors, measured_vectors, output_topics, outputs
from worm_sim.twin_params import config_from, PARAMETERS, reconfigure, startup_line


__all__ = ['TwinNode', 'main']


class TwinNode(ros.Node):
    """The digital twin: physics stepped by a timer, messages in and out per mode."""

    def __init__(self) -> None:
        super().__init__('twin')
        config = declare(self, PARAMETERS, config_from)
        try:
            self._loop = TickLoop(config.physics_rate, config.publish_rate, config.real_time,
                                  config.max_catch_up, config.diagnostics_period)
            self._core = TwinCore(config)
        except SimError as err:
            self.get_logger().fatal(f'twin cannot start: {err}')
            raise
        self._names = list(config.joint_names)
        self._status = TwinStatus(config.diagnostics_period)
        self._refusal_log = RefusalLog(prefix='refused: ')
        self._make_io()
        self._tick_timer = self._make_tick_timer()
        self._diagnostics = Diagnostics(self, self._health, config.diagnostics_period)
        on_change(self, PARAMETERS, self._reconfigure)
        self.get_logger().info(startup_line(config, self._core.world.ground_mu))

    def _now(self) -> float:
        """The node clock [s], the loop's tick clock."""
        return float(self.get_clock().now().nanoseconds * 1e-9)

    def _make_io(self) -> None:
        mode = self._core.mode
        kinds = {'joints': messages.JointState, 'odom': messages.Odometry, 'range': messages.Range,
                 'tf': messages.TFMessage, 'clock': messages.Clock,
                 'divergence': messages.TwinDivergence}
        qos = {'range': ros.qos_profile_sensor_data, 'tf': ros.QoSProfile(depth=100)}
        self._pubs = {name: self.create_publisher(kinds[name], topic, qos.get(name, 10))
                      for name, topic in output_topics(self._core.config).items()}
        if mode in (TwinMode.SIM, TwinMode.TWIN):
            self.create_subscription(messages.JointState, 'joint_commands', self._on_commands, 10)
        if mode in (TwinMode.SHADOW, TwinMode.TWIN):
            self.create_subscription(messages.JointState, 'joint_states', self._on_measured, 10)

    def _make_tick_timer(self) -> Any:
        fast = not self._core.config.real_time  # as fast as possible: on the steady clock
        clock = ros.Clock(clock_type=ros.ClockType.STEADY_TIME) if fast else None
        return self.create_timer(self._loop.timer_period, self._tick, clock=clock)

    def _on_commands(self, msg: Any) -> None:
        # A position command acts from the physics step of its arrival, not from the last tick.
        stamp = self._loop.sim_time_at(self._now())
        try:
            positions, efforts = command_vectors(msg, self._names, self._core.config.control)
            self._core.command(positions, efforts, stamp)
        except CommandError as err:
            self._refuse(str(err))

    def _on_measured(self, msg: Any) -> None:
        shadow = self._core.mode is TwinMode.SHADOW
        try:
            self._core.hardware_state(*measured_vectors(msg, self._names, velocity=shadow))
        except CommandError as err:
            self._refuse(str(err))

    def _refuse(self, reason: str) -> None:
        self._status.refuse(reason, self._now())
        self._refusal_log.warn(self.get_logger(), reason)

    def _reconfigure(self, changes: dict[str, Any]) -> None:
        old = self._core.config
        config = reconfigure(old, changes)
        self._core.reconfigure(config)
        self._loop.retime(config.publish_rate, config.max_catch_up, config.diagnostics_period)
        self._status.retime(config.diagnostics_period)
        if config.publish_rate != old.publish_rate and config.real_time:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = self._make_tick_timer()
        if config.diagnostics_rate != old.diagnostics_rate:
            self._diagnostics.set_period(config.diagnostics_period)

    def _tick(self) -> None:
        start = time.perf_counter()
        now = self.get_clock().now().nanoseconds
        steps = self._loop.steps_due(now * 1e-9)
        if steps == 0:
            return
        try:
            out = self._core.advance(steps / self._loop.rate)
            self._status.error = ''
        except SimError as err:
            self._status.error = f'physics step failed: {err}'
            self.get_logger().error(self._status.error, throttle_duration_sec=2.0)
            return
        config = self._core.config
        ns = now if config.real_time else round(out.stamp * 1e9)
        for name, msg in outputs(self._names, out, ns, config.divergence_window,
                                 self._loop.pace, self._pubs):
            self._pubs[name].publish(msg)
        self._loop.done(steps, time.perf_counter() - start)

    def _health(self) -> list[Health]:
        core, now = self._core, self._now()
        report = core.divergence.report() if core.mode is TwinMode.TWIN else None
        return self._status.statuses(core.config, self._loop.stats(now), now, report, core.time)

    def destroy_node(self) -> None:
        """Release the physics, then the node's entities."""
        self._core.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run the twin node until shut down; 1 if its parameters are refused."""
    return spin_node(TwinNode, args, (SimError,))


if __name__ == '__main__':
    raise SystemExit(main())
