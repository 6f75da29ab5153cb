"""
The gait planner: commands in, joint setpoints out, advanced by an explicit ``dt``. No ROS.

Rules (docs/gait.md has the full table):
- START from IDLE plays home → A → B → home (or the reverse) ``cycles`` times (0 = forever).
  A START while RUNNING or STOPPING is queued and replaces the gait at the next home pose;
  while PAUSED it is queued and the motion resumes; while HALTED the body returns home first.
- STOP plans a trajectory from the current position and velocity to home (never a jump) and
  ends IDLE at home. PAUSE holds the setpoint; RESUME continues the same trajectory.
- A range reading below the gait's stop distance latches a halt: at the end of the current phase
  (a key pose) the planner stops there, HALTED, with the reason.
- A bad command is refused with the reason (also in ``status().reason``); nothing else changes.

The planner's values are defined with it: actions, states, requests, results, setpoints and
status. The integer values of :class:`Action` and :class:`PlannerState` are those of worm_msgs'
GaitCommand and GaitStatus constants, so the ROS node copies them across unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum, IntEnum
import math

import numpy as np

from worm_description.robot import default_robot, RobotParameters
from worm_gait.cycle import check_speed, CyclePlan, plan_cycle
from worm_gait.errors import GaitParameterError
from worm_gait.trajectory import Piecewise, Profile, Segment, Trajectory
from worm_gait.transitions import Transition


__all__ = ['Action', 'CommandResult', 'GaitPlanner', 'GaitRequest', 'PlannerState',
           'PlannerStatus', 'Setpoint']


class Action(IntEnum):
    """What a command asks for (GaitCommand.action)."""

    START = 1
    STOP = 2
    PAUSE = 3
    RESUME = 4


class PlannerState(IntEnum):
    """What the planner is doing (GaitStatus.state)."""

    IDLE = 0
    RUNNING = 1
    PAUSED = 2
    STOPPING = 3
    HALTED = 4


@dataclass(frozen=True)
class GaitRequest:
    """
    A command to the planner (the fields of GaitCommand).

    ``step_length`` η [m] > 0, ``phase_time`` [s] per transition > 0, ``cycles`` (0 = until
    stopped), ``direction`` +1 head-forward / −1 tail-forward (0 means +1), ``stop_distance`` [m]
    (0 = off). STOP, PAUSE and RESUME ignore everything but ``action``.
    """

    action: int
    step_length: float = 0.0
    phase_time: float = 1.0
    cycles: int = 0
    direction: int = 1
    stop_distance: float = 0.0


@dataclass(frozen=True)
class CommandResult:
    """Whether a command was accepted; ``reason`` says why not, ``note`` what happens next."""

    accepted: bool
    state: PlannerState
    reason: str = ''
    note: str = ''


@dataclass(frozen=True)
class Setpoint:
    """Desired joint positions [rad], velocities [rad/s] and accelerations [rad/s²], by name."""

    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]
    accelerations: tuple[float, ...]


@dataclass(frozen=True)
class PlannerStatus:
    """The planner's state (the fields of GaitStatus); θ [rad] and η [m] of the active gait."""

    state: PlannerState
    cycle: int
    cycles_requested: int
    phase: str
    phase_progress: float
    hump_angle: float
    step_length: float
    reason: str

    def milestone(self) -> PlannerStatus:
        """This status without its phase progress (the node sends gait/status when it changes)."""
        return replace(self, phase_progress=0.0)


S = PlannerState


class _Kind(Enum):
    GAIT = 'gait'        # phase ``index`` of the active gait's cycle
    HOME = 'home'        # to home, then IDLE (STOP) or the active gait (START from HALTED)


@dataclass
class _Gait:
    plan: CyclePlan
    trajectory: Trajectory
    cycles: int
    stop_distance: float


@dataclass
class _Motion:
    segment: Segment | Piecewise
    name: str
    kind: _Kind
    index: int = 0
    elapsed: float = 0.0


class GaitPlanner:
    """Pure gait planner; see the module docstring for its rules."""

    def __init__(self, robot: RobotParameters | None = None,
                 profile: Profile = Profile.CUBIC, stop_time: float = 1.0,
                 transition: Transition = Transition.JOINT) -> None:
        """Plan for ``robot``; ``stop_time`` [s] is the least time of a return home."""
        if not (math.isfinite(stop_time) and stop_time > 0):
            raise GaitParameterError(f'stop_time {stop_time} s must be finite and > 0')
        self._robot = robot or default_robot()
        self._profile = Profile(profile)
        self._transition = Transition(transition)
        self._stop_time = stop_time
        n = self._robot.n_joints
        self._q, self._qd, self._qdd = np.zeros(n), np.zeros(n), np.zeros(n)
        self._state = S.IDLE
        self._paused_from = S.RUNNING
        self._gait: _Gait | None = None
        self._pending: _Gait | None = None
        self._motion: _Motion | None = None
        self._last_phase = ''
        self._cycle = 0
        self._range = math.inf
        self._halt = ''
        self._reason = ''

    @property
    def robot(self) -> RobotParameters:
        """The robot planned for."""
        return self._robot

    # --- commands -------------------------------------------------------------------------

    def command(self, request: GaitRequest) -> CommandResult:
        """Apply a command; a refused one changes nothing but ``status().reason``."""
        handlers = {Action.START: self._start, Action.STOP: self._stop,
                    Action.PAUSE: self._pause, Action.RESUME: self._resume}
        try:
            handler = handlers[Action(request.action)]
        except ValueError:
            return self._refuse(f'unknown action {request.action}; expected 1..4 '
                                '(START, STOP, PAUSE, RESUME)')
        return handler(request)

    def update_range(self, distance_m: float) -> str:
        """
        Feed a range reading [m] as REP 117 defines it; '' if taken, else why it was ignored.

        −inf (detected, too close to measure) counts as 0 m, +inf (nothing in range) is clear;
        a NaN or negative reading is ignored (nothing changes) and the reason is returned.
        """
        if distance_m == -math.inf:
            distance_m = 0.0
        if math.isnan(distance_m) or distance_m < 0:
            return f'range reading {distance_m} m ignored (NaN or negative)'
        self._range = distance_m
        gait = self._gait
        if gait is not None and self._state in (S.RUNNING, S.PAUSED) and not self._halt \
                and 0 < gait.stop_distance and distance_m < gait.stop_distance:
            self._halt = (f'obstacle at {distance_m:.4g} m < stop distance '
                          f'{gait.stop_distance:.4g} m')
        return ''

    def check(self, request: GaitRequest) -> str:
        """Why a START of ``request`` would be refused now, or '' (nothing changes)."""
        gait = self._validate(request)
        return gait if isinstance(gait, str) else ''

    @property
    def queued(self) -> bool:
        """True while a START waits for the next home pose to replace the running gait."""
        return self._pending is not None

    def cycle_fraction(self) -> float:
        """How far through the current gait cycle the motion is, 0..1 (0 outside a cycle)."""
        m, gait = self._motion, self._gait
        if m is None or gait is None or m.kind is not _Kind.GAIT or self._state is S.IDLE:
            return 0.0
        phases = len(gait.trajectory.segments)
        return (m.index + min(m.elapsed / m.segment.duration, 1.0)) / phases

    def _refuse(self, reason: str) -> CommandResult:
        self._reason = reason
        return CommandResult(False, self._state, reason)

    def _accept(self, note: str = '') -> CommandResult:
        return CommandResult(True, self._state, '', note)

    def _validate(self, req: GaitRequest) -> _Gait | str:
        if isinstance(req.cycles, bool) or not isinstance(req.cycles, (int, np.integer)) \
                or req.cycles < 0:
            return f'cycles {req.cycles!r} must be an integer ≥ 0 (0 = until stopped)'
        if not (math.isfinite(req.stop_distance) and req.stop_distance >= 0):
            return f'stop distance {req.stop_distance} m must be finite and ≥ 0 (0 = off)'
        plan = plan_cycle(req.step_length, req.phase_time, self._robot,
                          req.direction or 1, self._profile, self._transition)
        if not plan.success or plan.trajectory is None:
            return plan.reason
        if 0 < req.stop_distance and self._range < req.stop_distance:
            return (f'obstacle at {self._range:.4g} m < stop distance '
                    f'{req.stop_distance:.4g} m')
        return _Gait(plan, plan.trajectory, int(req.cycles), req.stop_distance)

    def _start(self, req: GaitRequest) -> CommandResult:
        gait = self._validate(req)
        if isinstance(gait, str):
            return self._refuse(gait)
        self._reason = ''
        if self._state is S.IDLE:
            self._adopt(gait)
            return self._accept()
        if self._state is S.HALTED:
            self._halt = ''
            self._gait, self._pending = gait, None
            self._cycle = 0
            self._go_home(f'{self._last_phase.split("->")[-1]}->home')
            if self._motion is None:        # halted at home: start right away
                self._adopt(gait)
                return self._accept()
            self._state = S.RUNNING
            return self._accept('returning home, then the new gait starts')
        self._pending = gait
        if self._state is S.PAUSED:
            self._state = self._paused_from
        return self._accept('queued: replaces the running gait at the next home pose')

    def _stop(self, _req: GaitRequest) -> CommandResult:
        if self._state is S.IDLE:
            return self._accept('already idle at home')
        if self._state is S.STOPPING or (self._state is S.PAUSED
                                         and self._paused_from is S.STOPPING):
            self._pending = None
            self._state = S.STOPPING
            return self._accept('already returning home')
        name = f'{self._last_phase.split("->")[-1]}->home' if self._state is S.HALTED \
            else 'stop->home'
        if self._state is S.PAUSED:     # the held setpoint has zero velocity
            self._qd[:], self._qdd[:] = 0.0, 0.0
        self._pending, self._halt = None, ''
        self._go_home(name)
        if self._motion is None:
            self._finish_idle()
            return self._accept('already at home')
        self._state = S.STOPPING
        return self._accept()

    def _pause(self, _req: GaitRequest) -> CommandResult:
        if self._state not in (S.RUNNING, S.STOPPING):
            return self._refuse(f'PAUSE refused: the planner is {self._state.name}, not moving')
        self._paused_from, self._state = self._state, S.PAUSED
        return self._accept()

    def _resume(self, _req: GaitRequest) -> CommandResult:
        if self._state is not S.PAUSED:
            return self._refuse(f'RESUME refused: the planner is {self._state.name}, not paused')
        self._state = self._paused_from
        return self._accept()

    # --- motion ---------------------------------------------------------------------------

    def _adopt(self, gait: _Gait) -> None:
        self._gait, self._pending, self._cycle = gait, None, 0
        self._state = S.RUNNING
        self._begin_phase(0)

    def _begin_phase(self, index: int) -> None:
        assert self._gait is not None
        traj = self._gait.trajectory
        self._motion = _Motion(traj.segments[index], traj.names[index], _Kind.GAIT, index)

    def _go_home(self, name: str) -> None:
        """Plan from the current position and velocity to home; no motion if already there."""
        if np.abs(self._q).max() < 1e-12 and np.abs(self._qd).max() < 1e-12:
            self._motion = None
            return
        duration = self._gait.plan.phase_time if self._gait else self._stop_time
        duration = max(duration, self._stop_time)
        for _ in range(60):     # lengthen until the servos can follow
            seg = Segment.between(self._q, np.zeros_like(self._q), duration, self._profile,
                                  v0=self._qd, a0=self._qdd)
            if check_speed(Trajectory((name,), (seg,)), self._robot).ok:
                break
            duration *= 1.25
        self._motion = _Motion(seg, name, _Kind.HOME)

    def _finish_idle(self) -> None:
        self._state, self._motion = S.IDLE, None
        self._q[:], self._qd[:], self._qdd[:] = 0.0, 0.0, 0.0
        if self._pending is not None:
            self._adopt(self._pending)

    def _finish_motion(self) -> None:
        motion = self._motion
        assert motion is not None
        self._qd, self._qdd = np.zeros((2, self._q.size))
        self._last_phase = motion.name
        if motion.kind is _Kind.HOME:
            self._q = np.zeros_like(self._q)
            if self._state is S.STOPPING or self._gait is None:
                self._finish_idle()
            else:
                self._begin_phase(0)
            return
        assert self._gait is not None
        self._q = self._gait.plan.poses[motion.index + 1].array()   # exactly the key pose
        last = motion.index == len(self._gait.trajectory.segments) - 1
        self._cycle += int(last)
        if self._halt:
            self._state, self._motion, self._reason = S.HALTED, None, self._halt
        elif not last:
            self._begin_phase(motion.index + 1)
        elif self._pending is not None:
            self._adopt(self._pending)
        elif self._gait.cycles and self._cycle >= self._gait.cycles:
            self._state, self._motion = S.IDLE, None
        else:
            self._begin_phase(0)

    def step(self, dt: float) -> Setpoint:
        """Advance by ``dt`` [s] (finite, ≥ 0) and return the setpoint for the new time."""
        if not (math.isfinite(dt) and dt >= 0):
            raise GaitParameterError(f'dt {dt} s must be finite and ≥ 0')
        if self._state in (S.RUNNING, S.STOPPING):
            remaining = dt
            while self._motion is not None:
                m = self._motion
                if m.elapsed + remaining < m.segment.duration:
                    m.elapsed += remaining
                    self._q, self._qd, self._qdd = m.segment.sample(m.elapsed)
                    break
                remaining -= m.segment.duration - m.elapsed
                self._finish_motion()
                if self._state not in (S.RUNNING, S.STOPPING):
                    break
        return self.setpoint()

    def setpoint(self) -> Setpoint:
        """The current setpoint without advancing; PAUSED and HALTED hold with zero velocity."""
        moving = self._state in (S.RUNNING, S.STOPPING)
        zero = (0.0,) * self._q.size
        return Setpoint(self._robot.joint_names, tuple(self._q.tolist()),
                        tuple(self._qd.tolist()) if moving else zero,
                        tuple(self._qdd.tolist()) if moving else zero)

    def status(self) -> PlannerStatus:
        """State, cycle counts, phase and progress, θ and η of the last accepted gait, reason."""
        m, gait = self._motion, self._gait
        if self._state is S.HALTED:
            phase, progress = self._last_phase, 1.0
        elif m is None or self._state is S.IDLE:
            phase, progress = '', 0.0
        else:
            phase, progress = m.name, min(m.elapsed / m.segment.duration, 1.0)
        return PlannerStatus(
            self._state, self._cycle, gait.cycles if gait else 0, phase, progress,
            gait.plan.hump_angle if gait else 0.0, gait.plan.step_length if gait else 0.0,
            self._reason)
