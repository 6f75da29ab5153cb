"""
Forward kinematics of the planar N-link chain, four ways (thesis chapter 3).

:func:`fk_rotor` (G3+ rotors, eq. 3.1–3.6), :func:`fk_motor` (motor algebra, eq. 3.7–3.10),
:func:`fk_screw` (product of exponentials, eq. 3.11–3.17) and :func:`fk_closed_form` (eq. 3.18)
each return every chain point: head tip, joint_1 … joint_N, tail tip, shape (N + 2, 3) in
base_link's frame (see :mod:`worm_gait.kinematics.chain` for the convention).
"""

from __future__ import annotations

from collections.abc import Callable
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worm_gait.kinematics.chain import (
    body_length,
    fk_closed_form,
    home_points,
    link_direction,
    link_poses,
    LinkPoses,
    to_thesis_plane,
    validate_joints,
)
from worm_gait.kinematics.motor import fk_motor
from worm_gait.kinematics.rotor import fk_rotor
from worm_gait.kinematics.screw import fk_screw


__all__ = [
    'FkMethod',
    'LinkPoses',
    'body_length',
    'fk_closed_form',
    'fk_motor',
    'fk_rotor',
    'fk_screw',
    'forward_kinematics',
    'home_points',
    'link_direction',
    'link_poses',
    'to_thesis_plane',
    'validate_joints',
]


class FkMethod(str, Enum):
    """The four derivations of the forward kinematics."""

    ROTOR = 'rotor'
    MOTOR = 'motor'
    SCREW = 'screw'
    CLOSED_FORM = 'closed_form'


_METHODS: dict[FkMethod, Callable[[ArrayLike, float], NDArray[np.float64]]] = {
    FkMethod.ROTOR: fk_rotor,
    FkMethod.MOTOR: fk_motor,
    FkMethod.SCREW: fk_screw,
    FkMethod.CLOSED_FORM: fk_closed_form,
}


def forward_kinematics(q: ArrayLike, pitch: float,
                       method: FkMethod | str = FkMethod.CLOSED_FORM) -> NDArray[np.float64]:
    """All N + 2 chain points for joint vector ``q`` [rad] and link pitch [m] by ``method``."""
    return _METHODS[FkMethod(method)](q, pitch)
