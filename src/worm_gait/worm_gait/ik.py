"""
Inverse kinematics of the gait: step length η ↔ hump angle θ (thesis §3, Table 6.1).

After home → A the body shortens from (N + 1)·l to (N − 1)·l + 2l cos θ, so the tail is pulled
by η = 2l(1 − cos θ), and θ = arccos(1 − η / 2l). :func:`solve_step` refuses, with a reason naming
the bad value, what the robot cannot do.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from worm_description.robot import default_robot, RobotParameters
from worm_gait.errors import GaitParameterError
from worm_gait.gaits import hump_poses


__all__ = [
    'IKResult',
    'geometric_limit',
    'hump_angle',
    'max_step_length',
    'solve_step',
    'step_length',
]


@dataclass(frozen=True)
class IKResult:
    """Hump angle θ [rad] for step length η [m]; θ is NaN and ``reason`` says why on failure."""

    step_length: float
    hump_angle: float
    success: bool
    reason: str = ''

    @property
    def hump_angle_deg(self) -> float:
        """θ in degrees."""
        return math.degrees(self.hump_angle)


def step_length(theta: float, pitch: float) -> float:
    """η = 2l(1 − cos θ) [m]."""
    return 2.0 * pitch * (1.0 - math.cos(theta))


def geometric_limit(pitch: float) -> float:
    """The largest step the geometry allows, 4l (θ = 180°) [m]."""
    return 4.0 * pitch


def hump_angle(eta: float, pitch: float) -> float:
    """θ = arccos(1 − η / 2l) [rad] for 0 ≤ η ≤ 4l; GaitParameterError otherwise."""
    if not (math.isfinite(eta) and 0.0 <= eta <= geometric_limit(pitch)):
        raise GaitParameterError(
            f'step length η = {eta} m is outside [0, 4l = {geometric_limit(pitch):.4f} m]')
    return math.acos(1.0 - eta / (2.0 * pitch))


def _decimals(angle: float, bound: float) -> int:
    """Decimals (at least 2) that show ``angle`` [rad] apart from ``bound`` in degrees."""
    for decimals in range(2, 13):
        if f'{math.degrees(angle):.{decimals}f}' != f'{math.degrees(bound):.{decimals}f}':
            return decimals
    return 12


def _limit_violation(theta: float, robot: RobotParameters) -> str:
    limits = robot.limits()
    for pose in hump_poses(theta, robot.n_joints):
        for joint, angle, (lo, hi) in zip(robot.joints, pose.angles, limits, strict=True):
            if not lo <= angle <= hi:
                # Just past a bound, two decimals would print the bound itself.
                d = _decimals(angle, hi if angle > hi else lo)
                return (f'θ = {math.degrees(theta):.{d}f}° puts {joint.name} at '
                        f'{math.degrees(angle):+.{d}f}° in pose {pose.name}, outside its range '
                        f'[{math.degrees(lo):+.2f}°, {math.degrees(hi):+.2f}°]')
    return ''


def solve_step(eta: float, robot: RobotParameters | None = None) -> IKResult:
    """θ for step length ``eta`` [m] on ``robot``, or a refusal naming the bad value."""
    robot = robot or default_robot()
    nan = math.nan
    if not math.isfinite(eta):
        return IKResult(eta, nan, False, f'step length η = {eta} is not finite')
    if eta <= 0.0:
        return IKResult(eta, nan, False, f'step length η = {eta} m must be > 0')
    limit = geometric_limit(robot.pitch)
    if eta > limit:
        return IKResult(eta, nan, False,
                        f'step length η = {eta} m is beyond the geometric limit '
                        f'4l = {limit:.4f} m (θ = 180°)')
    theta = hump_angle(eta, robot.pitch)
    violation = _limit_violation(theta, robot)
    if violation:
        return IKResult(eta, nan, False, f'step length η = {eta} m: {violation}')
    return IKResult(eta, theta, True)


def max_step_length(robot: RobotParameters | None = None) -> float:
    """The largest η [m] whose gait keeps every joint inside its range on ``robot``."""
    robot = robot or default_robot()
    bound = math.pi
    probe = hump_poses(1.0, robot.n_joints)    # unit θ: angles are the signs
    for pose in probe:
        for sign, (lo, hi) in zip(pose.angles, robot.limits(), strict=True):
            if sign > 0:
                bound = min(bound, hi)
            elif sign < 0:
                bound = min(bound, -lo)
    return step_length(bound, robot.pitch)
