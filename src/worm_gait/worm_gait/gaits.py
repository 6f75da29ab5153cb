"""
The metachronal gaits of thesis §3 and §6: key poses, cycles and predicted displacement.

A hump is four consecutive joints at (+θ, −θ, −θ, +θ): a rising link, a level top link and a
falling link (positive angles lift the tailward link). For N = 5 joints (joint 1 at the head)
pose A = [0, +θ, −θ, −θ, +θ] (Gait 1, the hump at the tail end) and pose B = [+θ, −θ, −θ, +θ, 0]
(Gait 2, the hump at the head end). For N ≥ 5 the hump starts at the tail end (pose A) and moves
one joint headward per phase (poses B, C, …) until it reaches joint 1. The head-forward cycle is
home → A → B → … → home; the tail-forward cycle plays the same poses in reverse order.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from itertools import pairwise
import math

import numpy as np
from numpy.typing import NDArray

from worm_gait.errors import GaitParameterError


__all__ = [
    'Direction',
    'HUMP',
    'KeyPose',
    'MIN_JOINTS',
    'cycle_poses',
    'displacement_per_cycle',
    'displacement_upper_bound',
    'home_pose',
    'hump_pose',
    'hump_poses',
    'phase_names',
    'pose_a',
    'pose_b',
    'shift_extension',
]

#: Signs of the hump's four joint angles, headward first.
HUMP = (1.0, -1.0, -1.0, 1.0)
#: Fewest joints with two distinct hump poses (A and B).
MIN_JOINTS = 5
HOME = 'home'


class Direction(IntEnum):
    """Travel direction of the gait (worm_msgs/GaitCommand HEAD_FORWARD / TAIL_FORWARD)."""

    HEAD_FORWARD = 1
    TAIL_FORWARD = -1


@dataclass(frozen=True)
class KeyPose:
    """A named pose of the cycle: joint angles [rad], joint 1 (head) first."""

    name: str
    angles: tuple[float, ...]

    def array(self) -> NDArray[np.float64]:
        """The angles as a numpy array."""
        return np.array(self.angles, dtype=float)


def _check_joints(n_joints: int) -> None:
    if n_joints < MIN_JOINTS:
        raise GaitParameterError(f'the gait needs at least {MIN_JOINTS} joints, got {n_joints}')


def home_pose(n_joints: int = MIN_JOINTS) -> KeyPose:
    """All joints at 0: the straight body."""
    _check_joints(n_joints)
    return KeyPose(HOME, (0.0,) * n_joints)


def hump_pose(theta: float, n_joints: int, first: int) -> NDArray[np.float64]:
    """Joint angles with the hump on joints ``first`` … ``first + 3`` (0-based)."""
    _check_joints(n_joints)
    if not 0 <= first <= n_joints - len(HUMP):
        raise GaitParameterError(
            f'hump start {first} is outside 0..{n_joints - len(HUMP)} for {n_joints} joints')
    q = np.zeros(n_joints)
    q[first:first + len(HUMP)] = np.array(HUMP) * theta
    return q


def _pose_name(index: int) -> str:
    return chr(ord('A') + index) if index < 26 else f'P{index}'


def hump_poses(theta: float, n_joints: int = MIN_JOINTS) -> tuple[KeyPose, ...]:
    """The hump poses in head-forward order: A (hump at the tail end) … (hump at joint 1)."""
    _check_joints(n_joints)
    starts = range(n_joints - len(HUMP), -1, -1)
    return tuple(KeyPose(_pose_name(i), tuple(hump_pose(theta, n_joints, s).tolist()))
                 for i, s in enumerate(starts))


def pose_a(theta: float, n_joints: int = MIN_JOINTS) -> NDArray[np.float64]:
    """Pose A (Gait 1): the hump at the tail end; [0, +θ, −θ, −θ, +θ] for N = 5."""
    return hump_poses(theta, n_joints)[0].array()


def pose_b(theta: float, n_joints: int = MIN_JOINTS) -> NDArray[np.float64]:
    """Pose B (Gait 2): the hump one joint headward of A; [+θ, −θ, −θ, +θ, 0] for N = 5."""
    return hump_poses(theta, n_joints)[1].array()


def cycle_poses(theta: float, n_joints: int = MIN_JOINTS,
                direction: Direction | int = Direction.HEAD_FORWARD) -> tuple[KeyPose, ...]:
    """Key poses of one cycle, home first and last: home → A → B → … → home (or reversed)."""
    humps = hump_poses(theta, n_joints)
    if Direction(direction) is Direction.TAIL_FORWARD:
        humps = humps[::-1]
    home = home_pose(n_joints)
    return (home, *humps, home)


def phase_names(poses: tuple[KeyPose, ...]) -> tuple[str, ...]:
    """Names of the transitions between consecutive key poses, e.g. ('home->A', 'A->B', …)."""
    return tuple(f'{a.name}->{b.name}' for a, b in pairwise(poses))


def displacement_per_cycle(eta: float, direction: Direction | int = Direction.HEAD_FORWARD
                           ) -> float:
    """Head displacement along x per cycle predicted by kinematics: ±η [m]."""
    return float(Direction(direction)) * eta


def shift_extension(theta: float, pitch: float) -> float:
    """
    Largest body extension while the hump moves one joint (A → B), beyond L = 4l + 2l cos θ.

    With all joints on the same time scaling s ∈ [0, 1] the end links stay level and the body
    length is L(s) = 2l + 2l (cos sθ + cos (1 − s)θ), largest at s = ½:
    ΔL = 4l cos(θ/2) (1 − cos(θ/2)).
    """
    c = math.cos(theta / 2.0)
    return 4.0 * pitch * c * (1.0 - c)


def displacement_upper_bound(eta: float, pitch: float, n_joints: int = MIN_JOINTS) -> float:
    """
    Kinematic upper bound of the displacement per cycle: η plus every shift's extension.

    Each of the N − 4 hump shifts lengthens the body by :func:`shift_extension` and shortens it
    again; if the tail held during the lengthening and the head during the shortening, each
    would add that much. θ follows from η = 2l(1 − cos θ).
    """
    _check_joints(n_joints)
    theta = math.acos(1.0 - eta / (2.0 * pitch))
    return eta + (n_joints - len(HUMP)) * shift_extension(theta, pitch)
