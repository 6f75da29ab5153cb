"""
The 3D scene: the robot's and the twin's frame trees from their joint states (pure).

The URDF (:mod:`worm_sim.urdf`) chains ``link_1`` → … → ``link_6``: ``joint_i`` sits at
(−pitch, 0, 0) of ``link_i`` and turns about +y, and ``range_link`` is fixed at
(0, 0, sensor_height) of ``link_1``. :class:`Scene` turns each JointState into those transforms
for two trees under one root frame, ``world``: the hardware's frames as the URDF names them, the
twin's with the prefix ``twin/``, its root ``twin_offset`` metres beside the hardware's along y,
so that Foxglove draws the twin as a ghost next to the robot (two URDF layers, one with the frame
prefix ``twin/``). Each root rests the head link on the ground (z = half its height).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import math

from worm_description.robot import default_robot, RobotParameters


__all__ = ['ROOT_FRAME', 'TWIN_PREFIX', 'Frame', 'Scene', 'chain_frames']

ROOT_FRAME = 'world'
TWIN_PREFIX = 'twin/'
_IDENTITY = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Frame:
    """One transform: ``child`` in ``parent``, a translation [m] and a quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def chain_frames(robot: RobotParameters, positions: Mapping[str, float], prefix: str,
                 offset_y: float) -> list[Frame]:
    """The frames of one tree: root, one per joint (a missing or non-finite angle is 0), range."""
    links = [prefix + link.name for link in robot.links]
    frames = [Frame(ROOT_FRAME, links[0], (0.0, offset_y, robot.links[0].size[2] / 2),
                    _IDENTITY)]
    for i, joint in enumerate(robot.joints):
        angle = positions.get(joint.name, 0.0)
        angle = angle if math.isfinite(angle) else 0.0
        frames.append(Frame(links[i], links[i + 1], (-robot.pitch, 0.0, 0.0),
                            (0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2))))
    frames.append(Frame(links[0], prefix + 'range_link', (0.0, 0.0, robot.sensor_height),
                        _IDENTITY))
    return frames


class Scene:
    """The last joint positions of the hardware (``robot``) and the ``twin``, as frames."""

    def __init__(self, twin_offset: float, robot: RobotParameters | None = None) -> None:
        self._robot = robot or default_robot()
        self._offsets = {'robot': ('', 0.0), 'twin': (TWIN_PREFIX, twin_offset)}
        self._positions: dict[str, dict[str, float]] = {'robot': {}, 'twin': {}}

    def update(self, tree: str, positions: Mapping[str, float]) -> list[Frame]:
        """Take ``tree``'s (robot or twin) new joint positions; that tree's frames."""
        known = self._positions[tree]
        known.update(positions)
        prefix, offset = self._offsets[tree]
        return chain_frames(self._robot, known, prefix, offset)
