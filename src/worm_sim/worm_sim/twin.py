"""
The twin node's pure core: an explicit step API for the modes ``sim``, ``shadow`` and ``twin``.

- ``sim``: :meth:`TwinCore.command` (positions, or efforts in torque control) moves the robot;
  :meth:`TwinCore.advance` returns joint states, odometry and range.
- ``shadow``: :meth:`TwinCore.follow` gives measured joint states; the sim joints are driven to
  them (extrapolated with the measured velocity between samples) and the physics estimates the
  body's motion and the range.
- ``twin``: runs the same commands as the hardware; :meth:`TwinCore.measure` compares the
  measured joint positions with the twin's and updates the divergence report.

With ``servo_delay`` L > 0, position commands are kept with their stamps and the servo setpoint
at time t is the command stream at t − L, linear between consecutive commands (as the LX-16A
ramps over a move time) and held after the latest one. With L = 0 a command applies at its
stamp: at once when it has none or it is past, else from the first physics step at or after it.
The twin node stamps commands with the sim time of their arrival, so a command that arrives
between two ticks does not act on the steps before it.

Odometry is the pose of ``base_link`` in ``odom`` (the world frame, in which the robot starts at
the origin) and its twist expressed in ``base_link``, as nav_msgs/Odometry specifies.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, fields
import math
from types import TracebackType
from typing import Sequence

import numpy as np

from worm_description.robot import RobotParameters
from worm_sim.config import ControlKind, RUNTIME_FIELDS, TwinConfig, TwinMode
from worm_sim.divergence import DivergenceMonitor, DivergenceReport
from worm_sim.errors import CommandError, ModeError, SimConfigError
from worm_sim.sensor import RangeReading, RangeSensor
from worm_sim.world import ContactState, World


__all__ = ['JointStateOut', 'Odometry', 'TwinCore', 'TwinOutput']

#: Shadow mode extrapolates a measurement with its velocity for at most this long [s].
SHADOW_HOLD = 0.1


@dataclass(frozen=True)
class JointStateOut:
    """sensor_msgs/JointState content: names, positions [rad], velocities, efforts [N·m]."""

    name: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


@dataclass(frozen=True)
class Odometry:
    """Pose of base_link in odom (quaternion x, y, z, w) and its twist in base_link."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    linear: tuple[float, float, float]
    angular: tuple[float, float, float]


@dataclass(frozen=True)
class TwinOutput:
    """
    What the node publishes after an advance.

    ``range`` is None when no reading was due; ``divergence`` is the report of the latest
    measurement since the previous advance (mode twin), None when none arrived.
    """

    stamp: float
    joints: JointStateOut
    odometry: Odometry
    contacts: ContactState
    range: RangeReading | None
    divergence: DivergenceReport | None


def _vector(values: Sequence[float], n: int, what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise CommandError(f'{what} needs {n} finite values, got {list(np.ravel(values))}')
    return arr


class TwinCore:
    """One world, one sensor and the mode's bookkeeping; time advances only in :meth:`advance`."""

    def __init__(self, config: TwinConfig | None = None,
                 robot: RobotParameters | None = None) -> None:
        """Build the world for ``config`` (default: mode sim on wood) and its robot."""
        self.config = cfg = config or TwinConfig()
        self.robot = robot or cfg.robot
        self.world = World(self.robot, cfg.physics, cfg.surface, cfg.friction,  # type: ignore[arg-type]
                           cfg.scene, cfg.servo)
        self.sensor = RangeSensor(self.world, cfg.sensor, seed=cfg.seed)
        self.divergence = DivergenceMonitor(self.robot.n_joints, cfg.divergence_window,
                                            cfg.divergence_threshold)
        self._n = self.robot.n_joints
        self._reset_state()

    def _reset_state(self) -> None:
        self._next_range = 0.0
        self._follow: tuple[float, np.ndarray, np.ndarray] | None = None
        self._report: DivergenceReport | None = None
        self._pending: deque[tuple[float, np.ndarray]] = deque()
        #: L = 0: position commands stamped ahead of the sim, applied when it reaches them.
        self._held: deque[tuple[float, np.ndarray]] = deque()
        self._setpoint: np.ndarray | None = None

    @property
    def mode(self) -> TwinMode:
        """The configured mode."""
        return self.config.mode

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.world.time

    def reconfigure(self, config: TwinConfig) -> None:
        """
        Take ``config`` while running: only its :data:`RUNTIME_FIELDS` may differ.

        The divergence window and threshold apply from the next report (the samples are kept),
        the node's loop fields are the node's to apply; a change of any other field raises
        SimConfigError naming it, and nothing changes.
        """
        fixed = [f.name for f in fields(TwinConfig) if f.name not in RUNTIME_FIELDS
                 and getattr(config, f.name) != getattr(self.config, f.name)]
        if fixed:
            raise SimConfigError(f'{", ".join(fixed)} cannot change while the twin runs')
        self.divergence.retune(config.divergence_window, config.divergence_threshold)
        self.config = config

    def reset(self, positions: Sequence[float] | None = None) -> None:
        """Back to the origin at ``positions`` (default home); forget measurements."""
        self.world.reset(None if positions is None else _vector(positions, self._n, 'reset'))
        self.divergence.reset()
        self._reset_state()

    def command(self, positions: Sequence[float] | None = None,
                efforts: Sequence[float] | None = None, stamp: float | None = None) -> None:
        """
        Modes sim and twin: position targets [rad] (servo) or joint torques [N·m] (torque).

        ``stamp`` [s, sim time] is when the position command was issued (default: now); it
        matters only with ``servo_delay`` > 0. Stamps before the previous one count as it.
        """
        if self.mode is TwinMode.SHADOW:
            raise ModeError('mode shadow takes measured joint states (follow), not commands')
        if self.config.control is ControlKind.SERVO:
            if positions is None:
                raise CommandError('control servo needs positions')
            q = _vector(positions, self._n, 'positions')
            if self.config.servo_delay == 0:
                self._command_at(q, stamp)
                return
            when = self.time if stamp is None else float(stamp)
            if not math.isfinite(when):
                raise CommandError(f'command stamp {stamp} must be finite')
            if self._pending:
                when = max(when, self._pending[-1][0])
            self._pending.append((when, q))
        else:
            if efforts is None:
                raise CommandError('control torque needs efforts')
            self.world.servo.command_torques(_vector(efforts, self._n, 'efforts'))

    def _command_at(self, q: np.ndarray, stamp: float | None) -> None:
        if stamp is not None and not math.isfinite(stamp):
            raise CommandError(f'command stamp {stamp} must be finite')
        if stamp is None or stamp <= self.time + 1e-9:
            self._held.clear()      # a newer command supersedes those not yet reached
            self.world.servo.command_positions(q)
        else:
            self._held.append((float(stamp), q))

    def follow(self, positions: Sequence[float], velocities: Sequence[float] | None = None,
               stamp: float | None = None) -> None:
        """Mode shadow: the measured joint state at ``stamp`` (default: now) to follow."""
        if self.mode is not TwinMode.SHADOW:
            raise ModeError(f'follow is for mode shadow, not {self.mode.value}')
        q = _vector(positions, self._n, 'positions')
        v = np.zeros(self._n) if velocities is None else _vector(velocities, self._n,
                                                                  'velocities')
        self._follow = (self.time if stamp is None else float(stamp), q, v)

    def measure(self, positions: Sequence[float], stamp: float | None = None
                ) -> DivergenceReport:
        """Mode twin: compare the hardware's joint positions with the twin's now."""
        if self.mode is not TwinMode.TWIN:
            raise ModeError(f'measure is for mode twin, not {self.mode.value}')
        q = _vector(positions, self._n, 'positions')
        twin = self.world.joint_positions()
        self._report = self.divergence.update(self.time if stamp is None else stamp, twin, q)
        return self._report

    def hardware_state(self, positions: Sequence[float],
                       velocities: Sequence[float] | None = None) -> None:
        """The hardware's measured joint state: followed (shadow) or compared (twin, positions)."""
        if self.mode is TwinMode.TWIN:
            self.measure(positions)
        else:
            self.follow(positions, velocities)

    def advance(self, dt: float) -> TwinOutput:
        """Advance by ``dt`` [s] (rounded to whole physics steps, at least one)."""
        if not (math.isfinite(dt) and dt > 0):
            raise CommandError(f'advance dt {dt} s must be finite and > 0')
        steps = max(1, int(round(dt * self.world.physics.rate)))
        reading = None
        for _ in range(steps):
            if self._follow is not None:
                self._drive_to_measured()
            if self._pending:
                self._apply_delayed()
            while self._held and self._held[0][0] <= self.time + 1e-9:
                self.world.servo.command_positions(self._held.popleft()[1])
            self.world.step()
            if self.time + 1e-9 >= self._next_range:
                reading = self.sensor.read()
                self._next_range += 1.0 / self.config.sensor.rate
        return self._output(reading)

    def _apply_delayed(self) -> None:
        """Set the servo to the command stream at ``time − servo_delay`` (see the module)."""
        u = self.time - self.config.servo_delay
        pending = self._pending
        while len(pending) > 1 and pending[1][0] <= u:
            pending.popleft()
        s0, q0 = pending[0]
        if u < s0:
            return  # nothing has reached the servo yet
        if len(pending) == 1:
            target = q0
        else:
            s1, q1 = pending[1]
            target = q0 + (q1 - q0) * ((u - s0) / (s1 - s0)) if s1 > s0 else q1
        if self._setpoint is None or not np.array_equal(target, self._setpoint):
            self.world.servo.command_positions(target)
            self._setpoint = target

    def _drive_to_measured(self) -> None:
        assert self._follow is not None
        stamp, q, v = self._follow
        ahead = min(max(self.time + self.world.dt - stamp, 0.0), SHADOW_HOLD)
        self.world.servo.command_positions(q + v * ahead, v,
                                           time_constant=self.config.shadow_time_constant,
                                           limit_speed=False)

    def _output(self, reading: RangeReading | None) -> TwinOutput:
        q, v, tau = self.world.joint_states()
        joints = JointStateOut(self.robot.joint_names, tuple(q.tolist()), tuple(v.tolist()),
                               tuple(tau.tolist()))
        report, self._report = self._report, None       # each report once
        return TwinOutput(self.time, joints, self.odometry(), self.world.contacts(), reading,
                          report)

    def odometry(self) -> Odometry:
        """Pose of base_link in odom and its twist in base_link, now."""
        return Odometry(*self.world.base_odometry())

    def close(self) -> None:
        """Release the world."""
        self.world.close()

    def __enter__(self) -> TwinCore:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
