"""
The controller core that the controller node wraps: setpoints and measurements in, commands out.

Pure and clock-free: stamps and ``now`` are seconds from the caller's clock. Inputs are refused
with an InputError naming the bad value (NaN, unknown joint, mismatched lengths) before any state
changes, so a bad message never reaches the output. ``update(now)`` runs one law step with
``dt = now − previous update`` (the config's ``period`` for the first one) and returns a
``ControlOutput``; a measurement older than ``stale_timeout`` holds the last command and says so.
In ``servo`` mode the command is the position target θ_d + u clamped to the joint limits; in
``torque`` mode it is the law's output (a joint torque). ``observe_clock(now)`` resets the
controller when the caller's clock jumps back. ``trusted_stamp`` is the rule for the time an
input is taken at: its header stamp, or the receive time when the stamp is of another clock.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import math

import numpy as np

from worm_control.config import ControllerConfig
from worm_control.dynamics import ChainParameters, JointModel
from worm_control.errors import ConfigError, InputError
from worm_control.joint_trajectory import JointTrajectory, plan_trajectory, TrajectoryPoint
from worm_control.laws import FPID, Law, LawInput, PD, PID, SMC
from worm_description.robot import default_robot, RobotParameters


__all__ = ['STAMP_LEAD', 'STAMP_TRUST', 'ControlOutput', 'Controller', 'build_law',
           'trusted_stamp']


#: Longest extrapolation of an input to the control instant [s].
EXTRAPOLATION_LIMIT = 0.1
#: Header stamps older than this against the caller's clock are not trusted [s].
STAMP_TRUST = 1.0
#: Header stamps at most this far ahead of the caller's clock are trusted [s] (rounding, not skew).
STAMP_LEAD = 1e-3


def trusted_stamp(stamped: float, now: float, trust: float = STAMP_TRUST) -> float:
    """
    The time an input is taken at: its header stamp ``stamped``, else the receive time ``now``.

    The stamp is the sample time (the bus stamps at the read). A stamp of zero (not stamped),
    ahead of ``now`` or more than ``trust`` seconds behind it comes from another clock (a sim
    publishing its own time to a wall-clock node): ``now`` is used instead.
    """
    if stamped > 0.0 and now - trust < stamped <= now + STAMP_LEAD:
        return stamped
    return now


def _at(signal: _Signal, when: float | np.ndarray) -> np.ndarray:
    """
    The signal at ``when`` (per joint), moved from its stamp with its own velocity.

    Setpoints and measurements come from publishers that are not synchronised with the control
    timer; pairing the last samples as they are would put their sampling phase into the error as
    jitter of size velocity x period. The shift is capped so that a late input cannot run away.
    """
    shift = np.clip(when - signal.stamp, -EXTRAPOLATION_LIMIT, EXTRAPOLATION_LIMIT)
    return signal.position + signal.velocity * shift


def build_law(config: ControllerConfig, model: JointModel | None = None) -> Law:
    """The law that ``config`` names, with its per-joint gains and limits."""
    c, n = config, config.n
    limit = c.output_limit or None
    if c.law == 'pd':
        return PD(n, c.kp, c.kd, limit)
    if c.law == 'pid':
        return PID(n, c.kp, c.ki, c.kd, limit, c.integral_limit or None)
    if c.law == 'fpid':
        return FPID(n, c.kp, c.ki, c.kd, c.lam, c.mu, c.memory, limit, c.integral_limit or None)
    return SMC(n, c.beta, c.ks, c.boundary, model if c.mode == 'torque' else None, limit)


@dataclass(frozen=True)
class ControlOutput:
    """
    One update: per-joint command (None until ready), components, error and flags.

    ``desired``, ``measured`` and ``error = desired − measured`` are what the law used: the
    setpoint carried to the measurement's stamp, and the measurement.
    """

    names: tuple[str, ...]
    command: np.ndarray | None
    components: dict[str, np.ndarray] = field(default_factory=dict)
    error: np.ndarray | None = None
    desired: np.ndarray | None = None
    measured: np.ndarray | None = None
    stale: bool = False
    ready: bool = False
    reason: str = ''
    law: str = ''
    mode: str = ''


@dataclass
class _Signal:
    """Latest per-joint values of a setpoint or measurement stream."""

    n: int
    position: np.ndarray = field(init=False)
    velocity: np.ndarray = field(init=False)
    stamp: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.position = np.full(self.n, np.nan)
        self.velocity = np.zeros(self.n)
        self.stamp = np.full(self.n, -np.inf)

    def missing(self) -> list[int]:
        return [int(i) for i in np.flatnonzero(np.isnan(self.position))]


class Controller:
    """Runs one control law over named joints; see the module docstring."""

    def __init__(self, config: ControllerConfig, robot: RobotParameters | None = None,
                 model: JointModel | None = None) -> None:
        self._robot = robot or default_robot()
        self._model = model
        self._clock: float | None = None
        self._apply(config)

    def _build(self, config: ControllerConfig) -> Law:
        model = None
        if config.law == 'smc' and config.mode == 'torque' and config.use_model:
            if self._model is None:
                if config.n != self._robot.n_joints:
                    raise ConfigError(f'smc model needs {self._robot.n_joints} joints, '
                                      f'config has {config.n}')
                self._model = JointModel(ChainParameters.from_robot(self._robot))
            model = self._model
        return build_law(config, model)

    def _apply(self, config: ControllerConfig, law: Law | None = None) -> None:
        self.law = law or self._build(config)
        self.config = config
        self._index = {name: i for i, name in enumerate(config.joint_names)}
        self._limits = np.asarray(config.joint_limits, float)
        self.reset()

    def reset(self) -> None:
        """Forget inputs, the law's memory and the last command."""
        self._setpoint = _Signal(self.config.n)
        self._measured = _Signal(self.config.n)
        self._last: np.ndarray | None = None
        self._last_time: float | None = None
        self._trajectory: JointTrajectory | None = None
        self._pending: JointTrajectory | None = None
        self.law.reset()

    def observe_clock(self, now: float) -> str | None:
        """
        Note the caller's clock at ``now``: if it went back, reset and return why, else None.

        A clock that jumps back (a sim or a bag restarted under ``use_sim_time``) puts every
        input in the future and makes dt negative: the inputs and the law's memory are dropped
        and the controller waits for new inputs.
        """
        last, self._clock = self._clock, now
        if last is None or now >= last:
            return None
        self.reset()
        return (f'clock jumped back by {last - now:.3f} s; controller reset, '
                'waiting for new inputs')

    def reconfigure(self, config: ControllerConfig) -> None:
        """
        Run with ``config`` from now on; ConfigError if its law cannot be built (config kept).

        The law is rebuilt (its integral or history restarts); inputs and the last command are
        kept unless the joint names change.
        """
        law = self._build(config)
        kept = (self._setpoint, self._measured, self._last, self._last_time, self._trajectory,
                self._pending)
        same_joints = config.joint_names == self.config.joint_names
        self._apply(config, law)
        if same_joints:
            (self._setpoint, self._measured, self._last, self._last_time, self._trajectory,
             self._pending) = kept

    def _parse(self, kind: str, names: Sequence[str], positions: Sequence[float],
               velocities: Sequence[float], stamp: float) -> tuple[list[int], np.ndarray,
                                                                   np.ndarray | None]:
        if len(positions) != len(names):
            raise InputError(f'{kind}: {len(positions)} positions for {len(names)} names')
        if len(velocities) not in (0, len(names)):
            raise InputError(f'{kind}: {len(velocities)} velocities for {len(names)} names')
        if not (isinstance(stamp, (int, float)) and math.isfinite(stamp)):
            raise InputError(f'{kind}: stamp {stamp!r} is not a finite time')
        if len(set(names)) != len(names):
            raise InputError(f'{kind}: repeated joint names in {list(names)}')
        idx = []
        for name in names:
            if name not in self._index:
                raise InputError(f'{kind}: unknown joint {name!r} (known: '
                                 f'{", ".join(self.config.joint_names)})')
            idx.append(self._index[name])
        pos = np.asarray(positions, float)
        vel = np.asarray(velocities, float) if len(velocities) else None
        for label, arr in (('position', pos), ('velocity', vel)):
            if arr is not None and not np.all(np.isfinite(arr)):
                i = int(np.argmax(~np.isfinite(arr)))
                raise InputError(f'{kind}: {label} of {names[i]} is {arr[i]}')
        return idx, pos, vel

    def set_setpoint(self, names: Sequence[str], positions: Sequence[float],
                     velocities: Sequence[float] = (), stamp: float = 0.0) -> None:
        """Desired positions [rad] (and velocities [rad/s], default 0) of some or all joints."""
        idx, pos, vel = self._parse('setpoint', names, positions, velocities, stamp)
        owned = set() if self._trajectory is None else {
            self._index[n] for n in self._trajectory.names}
        keep = [k for k, i in enumerate(idx) if i not in owned]  # a trajectory runs them
        idx = [idx[k] for k in keep]
        self._setpoint.position[idx] = pos[keep]
        self._setpoint.velocity[idx] = 0.0 if vel is None else vel[keep]
        self._setpoint.stamp[idx] = stamp

    def set_trajectory(self, names: Sequence[str], points: Sequence[TrajectoryPoint],
                       start: float, now: float) -> JointTrajectory:
        """
        Follow a joint trajectory from ``start`` [s]; TrajectoryError if it is refused.

        It replaces the running one from its start (a later start: the present setpoints run
        until then). While it runs it supplies the setpoints of its joints, and joint setpoints
        for them are not taken; after its last point that point stays the setpoint until the
        next setpoint of the joint.
        """
        current = self.setpoint_at(names, now)
        trajectory = plan_trajectory(self.config.joint_names, self.config.joint_limits, names,
                                     points, start, now, current)
        self._pending = trajectory
        self._advance(now)
        return trajectory

    def setpoint_at(self, names: Sequence[str], when: float) -> np.ndarray:
        """The setpoint of ``names`` at ``when`` (a running trajectory's), NaN where none."""
        values = _at(self._setpoint, when)
        if self._trajectory is not None:
            sample = self._trajectory.sample(when)
            if sample is not None:
                values[[self._index[n] for n in sample.names]] = sample.positions
        return np.array([values[self._index[n]] if n in self._index else np.nan
                         for n in names])

    @property
    def trajectory(self) -> JointTrajectory | None:
        """The trajectory that supplies setpoints now, if any (till its last point)."""
        return self._trajectory

    @property
    def pending_trajectory(self) -> JointTrajectory | None:
        """A trajectory accepted with a later start, if any."""
        return self._pending

    def _advance(self, now: float) -> None:
        """Start a pending trajectory that is due; write the running one's setpoint at now."""
        if self._pending is not None and now >= self._pending.start:
            self._trajectory, self._pending = self._pending, None
        if self._trajectory is None:
            return
        sample = self._trajectory.sample(now)
        if sample is None:
            return
        idx = [self._index[n] for n in sample.names]
        self._setpoint.position[idx] = sample.positions
        self._setpoint.velocity[idx] = sample.velocities
        self._setpoint.stamp[idx] = now
        if sample.done:
            self._trajectory = None

    def set_measurement(self, names: Sequence[str], positions: Sequence[float],
                        velocities: Sequence[float] = (), stamp: float = 0.0) -> None:
        """Measured positions (and velocities; else a backward difference over the stamps)."""
        idx, pos, vel = self._parse('measurement', names, positions, velocities, stamp)
        m = self._measured
        if vel is None:
            old_p, old_t = m.position[idx], m.stamp[idx]
            span = stamp - old_t
            fresh = np.isfinite(old_p) & (span > 0)
            safe = np.where(fresh, span, 1.0)
            vel = np.where(fresh, (pos - np.nan_to_num(old_p)) / safe, m.velocity[idx])
        m.position[idx] = pos
        m.velocity[idx] = vel
        m.stamp[idx] = stamp

    def _hold(self, reason: str, stale: bool = False) -> ControlOutput:
        """The last command again; the error as the law would take it now, once it can."""
        desired = measured = error = None
        if not (self._setpoint.missing() or self._measured.missing()):
            desired = _at(self._setpoint, self._measured.stamp)
            measured = self._measured.position.copy()
            error = desired - measured
        return ControlOutput(self.config.joint_names, None if self._last is None
                             else self._last.copy(), error=error, desired=desired,
                             measured=measured, stale=stale, ready=False, reason=reason,
                             law=self.config.law, mode=self.config.mode)

    def update(self, now: float) -> ControlOutput:
        """One control step at time ``now`` [s]."""
        if not (isinstance(now, (int, float)) and math.isfinite(now)):
            raise InputError(f'update: now {now!r} is not a finite time')
        self._advance(now)
        names = self.config.joint_names
        for kind, sig in (('setpoint', self._setpoint), ('measurement', self._measured)):
            if sig.missing():
                return self._hold(f'no {kind} yet for '
                                  f'{", ".join(names[i] for i in sig.missing())}')
        age = now - float(np.min(self._measured.stamp))
        if age > self.config.stale_timeout:
            return self._hold(f'measurement is {age:.3f} s old (timeout '
                              f'{self.config.stale_timeout} s); holding the last command', True)
        dt = self.config.period if self._last_time is None else now - self._last_time
        if dt <= 0:
            return self._hold(f'time did not advance (dt = {dt})')
        sp, ms = self._setpoint, self._measured
        # The error is taken at the measurement's instant: the setpoint is carried there with
        # its own velocity, so the sampling phase of two unsynchronised streams is not in it.
        desired = _at(sp, ms.stamp)
        out = self.law.step(LawInput(desired, sp.velocity, ms.position, ms.velocity), dt)
        command = out.u
        if self.config.mode == 'servo':
            command = np.clip(_at(sp, now) + out.u, self._limits[:, 0], self._limits[:, 1])
        self._last, self._last_time = command.copy(), now
        return ControlOutput(names, command, out.components, desired - ms.position,
                             desired, ms.position.copy(), stale=False, ready=True,
                             law=self.config.law, mode=self.config.mode)
