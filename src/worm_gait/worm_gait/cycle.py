"""
One gait cycle planned end to end: IK, key poses, trajectory and the servo speed check.

:func:`plan_cycle` is what the planner, the plot and the ``worm gait`` verb share; it returns a
:class:`CyclePlan` whose ``success`` is False with a ``reason`` naming the bad value when the
robot cannot do what was asked (see :func:`worm_gait.ik.solve_step` and :func:`check_speed`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_description.robot import default_robot, RobotParameters
from worm_gait.gaits import cycle_poses, Direction, KeyPose, phase_names
from worm_gait.ik import solve_step
from worm_gait.trajectory import Phase, Profile, Segment, Trajectory
from worm_gait.transitions import limit_excess, shift_phase, Transition, unroll_phase


__all__ = ['CyclePlan', 'SpeedCheck', 'check_speed', 'min_phase_time', 'plan_cycle']

#: Peak speed of a rest-to-rest segment over Δ/T: 3/2 for the cubic, 15/8 for the quintic.
PEAK_FACTOR = {Profile.CUBIC: 1.5, Profile.QUINTIC: 1.875}


@dataclass(frozen=True)
class SpeedCheck:
    """Whether a trajectory's peak joint speed is within the servo's rated speed."""

    ok: bool
    peak_speed: float
    max_speed: float
    joint: str
    phase: str
    reason: str = ''


def check_speed(trajectory: Trajectory, robot: RobotParameters | None = None) -> SpeedCheck:
    """Compare the trajectory's peak |q̇| with robot.servo.max_speed; the reason has the numbers."""
    robot = robot or default_robot()
    limit = robot.servo.max_speed
    peak, joint, seg = trajectory.peak_speed()
    name, phase = robot.joint_names[joint], trajectory.names[seg]
    if peak <= limit * (1.0 + 1e-9):
        return SpeedCheck(True, peak, limit, name, phase)
    seconds = trajectory.segments[seg].duration
    need = seconds * peak / limit
    reason = (f'{name} needs {peak:.3f} rad/s in {phase} (phase time {seconds:g} s) but the '
              f'servo is rated {limit:.3f} rad/s; phase time must be ≥ {need:.3f} s')
    return SpeedCheck(False, peak, limit, name, phase, reason)


def min_phase_time(theta: float, robot: RobotParameters | None = None,
                   profile: Profile = Profile.CUBIC) -> float:
    """Shortest phase time [s] the servos can follow at hump angle θ (largest change 2θ)."""
    robot = robot or default_robot()
    return PEAK_FACTOR[Profile(profile)] * 2.0 * abs(theta) / robot.servo.max_speed


@dataclass(frozen=True)
class CyclePlan:
    """A planned cycle, or why not: θ [rad], key poses, trajectory (None on failure)."""

    step_length: float
    phase_time: float
    direction: Direction
    hump_angle: float
    poses: tuple[KeyPose, ...]
    trajectory: Trajectory | None
    success: bool
    reason: str = ''


def plan_cycle(eta: float, phase_time: float, robot: RobotParameters | None = None,
               direction: Direction | int = Direction.HEAD_FORWARD,
               profile: Profile = Profile.CUBIC,
               transition: Transition | int = Transition.JOINT) -> CyclePlan:
    """Plan one cycle of step ``eta`` [m], ``phase_time`` [s] per transition, or refuse."""
    robot = robot or default_robot()
    try:
        heading = Direction(direction)
    except ValueError:
        return CyclePlan(eta, phase_time, Direction.HEAD_FORWARD, math.nan, (), None, False,
                         f'direction {direction} must be 1 (head-forward) or -1 (tail-forward)')
    ik = solve_step(eta, robot)
    if not ik.success:
        return CyclePlan(eta, phase_time, heading, math.nan, (), None, False, ik.reason)
    if not (math.isfinite(phase_time) and phase_time > 0):
        return CyclePlan(eta, phase_time, heading, ik.hump_angle, (), None, False,
                         f'phase time {phase_time} s must be finite and > 0')
    poses = cycle_poses(ik.hump_angle, robot.n_joints, heading)
    names = phase_names(poses)
    if Transition(transition) is Transition.JOINT:
        traj = Trajectory.through([p.angles for p in poses], names, phase_time, profile)
    else:
        phases = _anchored_phases(poses, phase_time, robot, heading, profile)
        if isinstance(phases, str):
            return CyclePlan(eta, phase_time, heading, ik.hump_angle, poses, None, False,
                             f'step length η = {eta} m: {phases}')
        traj = Trajectory(names, phases)
    speed = check_speed(traj, robot)
    if not speed.ok:
        return CyclePlan(eta, phase_time, heading, ik.hump_angle, poses, None, False,
                         f'step length η = {eta} m: {speed.reason}')
    return CyclePlan(eta, phase_time, heading, ik.hump_angle, poses, traj, True)


def _anchored_phases(poses: tuple[KeyPose, ...], phase_time: float, robot: RobotParameters,
                     heading: Direction, profile: Profile) -> tuple[Phase, ...] | str:
    """The anchored phases of :mod:`worm_gait.transitions` between the key poses, or why not."""
    angles = [np.array(p.angles) for p in poses]
    phases: list[Phase] = [Segment.between(angles[0], angles[1], phase_time, profile)]
    limits = robot.limits()
    for k, (a, b) in enumerate(zip(angles[1:-2], angles[2:-1], strict=True), start=1):
        shift = shift_phase(a, b, phase_time, robot.pitch, limits, profile)
        if isinstance(shift, str):
            return f'pose {poses[k].name} → {poses[k + 1].name}: {shift}' + _excess(a, b, robot)
        phases.append(shift)
    hump = [int(j) for j in np.flatnonzero(angles[-2])]
    pairs = [hump[0:2], hump[2:4]]
    if heading is Direction.TAIL_FORWARD:
        pairs = [pair[::-1] for pair in pairs[::-1]]
    phases.append(unroll_phase(angles[-2], phase_time, pairs, profile))
    return tuple(phases)


def _excess(a: np.ndarray, b: np.ndarray, robot: RobotParameters) -> str:
    """'; without the limits … takes joint_k to …°' for a refused shift, or ''."""
    limits = robot.limits()
    parts = [f'{robot.joints[k].name} to {math.degrees(angle):+.2f}° (range '
             f'[{math.degrees(limits[k][0]):+.2f}°, {math.degrees(limits[k][1]):+.2f}°])'
             for k, angle in limit_excess(a, b, robot.pitch, limits)]
    return f'; without the limits its path takes {", ".join(parts)}' if parts else ''
