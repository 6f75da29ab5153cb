"""
The robot's parameters: the one source every package reads.

Defaults are the thesis' robot (five Hiwonder LX-16A servos, six links). Symbols used across the
project: ``l`` link pitch (distance between neighbouring joint axes), ``η`` step length (head
displacement per gait cycle), ``θ`` hump angle of the gait.

Angle convention (REP 103): x forward (head direction), z up, every joint turns about +y; joint
``i`` sits between link ``i`` (headward) and link ``i + 1`` (tailward). Hardware mapping: servo ID
``i`` drives ``joint_i`` and ``angle = direction * (units - home) * 0.24 deg``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
import math
from typing import Any

from worm_description.errors import ParameterError


__all__ = [
    'DEG_PER_UNIT',
    'JointSpec',
    'LinkSpec',
    'RobotParameters',
    'SURFACES',
    'ServoSpec',
    'Surface',
    'default_robot',
    'surface',
]

#: LX-16A position resolution: 0..1000 units span 0..240 degrees.
DEG_PER_UNIT = 0.24
RAD_PER_UNIT = math.radians(DEG_PER_UNIT)
KG_CM_TO_NM = 9.80665e-2


@dataclass(frozen=True)
class ServoSpec:
    """Rated figures of the LX-16A (manufacturer manual and thesis §2)."""

    units_min: int = 0
    units_max: int = 1000
    move_time_max_ms: int = 30000
    #: Rated speed at 7.4 V: 0.19 s per 60 degrees (thesis); the manual says 0.16 s.
    seconds_per_60deg: float = 0.19
    #: Stall torque at 7.4 V: 19.5 kg·cm.
    stall_torque: float = 19.5 * KG_CM_TO_NM
    #: Servo body (x along the chain, y across, z up) [m] and mass [kg].
    body_size: tuple[float, float, float] = (0.04522, 0.02472, 0.0363)
    body_mass: float = 0.054
    voltage_min: float = 6.0
    voltage_max: float = 8.4
    temperature_max: float = 85.0

    @property
    def max_speed(self) -> float:
        """Rated no-load speed [rad/s]."""
        return math.radians(60.0) / self.seconds_per_60deg


@dataclass(frozen=True)
class JointSpec:
    """One revolute pitch joint and the servo that drives it."""

    name: str
    servo_id: int
    home_units: int
    direction: int = 1
    lower: float = -math.pi / 2
    upper: float = math.pi / 2

    def __post_init__(self) -> None:
        if not 0 <= self.servo_id <= 253:
            raise ParameterError(f'{self.name}: servo_id {self.servo_id} is outside 0..253')
        if self.direction not in (-1, 1):
            raise ParameterError(f'{self.name}: direction {self.direction} must be 1 or -1')
        if not 0 <= self.home_units <= 1000:
            raise ParameterError(f'{self.name}: home_units {self.home_units} is outside 0..1000')
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)
                and self.lower < self.upper):
            raise ParameterError(
                f'{self.name}: limits [{self.lower}, {self.upper}] must be finite and ordered')

    def servo_range(self, servo: ServoSpec) -> tuple[float, float]:
        """Joint angles [rad] reachable in the servo's 0..1000 units, given home and direction."""
        a = self.direction * (servo.units_min - self.home_units) * RAD_PER_UNIT
        b = self.direction * (servo.units_max - self.home_units) * RAD_PER_UNIT
        return (min(a, b), max(a, b))

    def effective_limits(self, servo: ServoSpec) -> tuple[float, float]:
        """The tighter of the joint limits and the servo range [rad]."""
        lo, hi = self.servo_range(servo)
        return (max(lo, self.lower), min(hi, self.upper))


@dataclass(frozen=True)
class LinkSpec:
    """One rigid link: a box of ``size`` [m] and ``mass`` [kg], joint axes ``pitch`` apart."""

    name: str
    mass: float
    size: tuple[float, float, float]

    def __post_init__(self) -> None:
        if not (self.mass > 0 and all(s > 0 for s in self.size)):
            raise ParameterError(f'{self.name}: mass {self.mass} and size {self.size} must be > 0')


@dataclass(frozen=True)
class Surface:
    """A ground surface: static and kinetic Coulomb friction against the robot (Table 6.2)."""

    name: str
    mu_static: float
    mu_kinetic: float

    def __post_init__(self) -> None:
        if not (0 < self.mu_kinetic <= self.mu_static):
            raise ParameterError(
                f'surface {self.name}: need 0 < mu_kinetic ({self.mu_kinetic}) '
                f'<= mu_static ({self.mu_static})')


#: Table 6.2 (steel on ...). Smooth fabric's μk is 0.15 in the table and 0.2 in one caption.
SURFACES: dict[str, Surface] = {
    'wood': Surface('wood', 0.6, 0.5),
    'paper': Surface('paper', 0.4, 0.3),
    'rugged_fabric': Surface('rugged_fabric', 0.5, 0.4),
    'smooth_fabric': Surface('smooth_fabric', 0.3, 0.15),
}


def surface(name: str) -> Surface:
    """Return the preset surface ``name`` or raise ParameterError listing the presets."""
    try:
        return SURFACES[name]
    except KeyError:
        raise ParameterError(
            f'unknown surface {name!r}; presets: {", ".join(sorted(SURFACES))}') from None


_HOMES = (498, 415, 548, 476, 366)
#: Link box: servo body length along the chain, bracket width across, servo height.
_LINK_SIZE = (0.0600, 0.0400, 0.0363)
_LINK_MASS = 0.070        # servo 54 g + brackets and screws
_TAIL_MASS = 0.060        # the tail has no bottom bracket
_SENSOR_MASS = 0.020      # ultrasonic range sensor and its mount on the head


def _default_links() -> tuple[LinkSpec, ...]:
    links = [LinkSpec('link_1', _LINK_MASS + _SENSOR_MASS, _LINK_SIZE)]
    links += [LinkSpec(f'link_{i}', _LINK_MASS, _LINK_SIZE) for i in range(2, 6)]
    links.append(LinkSpec('link_6', _TAIL_MASS, _LINK_SIZE))
    return tuple(links)


def _default_joints() -> tuple[JointSpec, ...]:
    return tuple(JointSpec(f'joint_{i + 1}', i + 1, home) for i, home in enumerate(_HOMES))


@dataclass(frozen=True)
class RobotParameters:
    """Everything about the robot's body that more than one package needs."""

    #: Distance between neighbouring joint axes, l [m]. Table 6.1 follows from η = 2l(1 − cos θ).
    pitch: float = 0.0762
    links: tuple[LinkSpec, ...] = field(default_factory=_default_links)
    joints: tuple[JointSpec, ...] = field(default_factory=_default_joints)
    servo: ServoSpec = field(default_factory=ServoSpec)
    #: Height of the range sensor's beam axis above the head link's origin [m].
    sensor_height: float = 0.025
    gravity: float = 9.81

    def __post_init__(self) -> None:
        if not self.pitch > 0:
            raise ParameterError(f'pitch {self.pitch} must be > 0')
        if len(self.links) != len(self.joints) + 1:
            raise ParameterError(
                f'{len(self.links)} links need {len(self.links) - 1} joints, '
                f'got {len(self.joints)}')
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ParameterError(f'joint names must be unique: {names}')
        ids = [j.servo_id for j in self.joints]
        if len(set(ids)) != len(ids):
            raise ParameterError(f'servo IDs must be unique: {ids}')

    @property
    def n_joints(self) -> int:
        """Number of joints N (links are N + 1)."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, head end first."""
        return tuple(j.name for j in self.joints)

    @property
    def link_masses(self) -> tuple[float, ...]:
        """Link masses [kg], head first."""
        return tuple(link.mass for link in self.links)

    def limits(self) -> tuple[tuple[float, float], ...]:
        """Effective joint limits [rad]: joint limits intersected with the servo range."""
        return tuple(j.effective_limits(self.servo) for j in self.joints)

    def with_overrides(self, values: Mapping[str, Any]) -> RobotParameters:
        """
        Return a copy with per-joint lists and scalars replaced.

        Keys: ``pitch``, ``sensor_height``, ``gravity`` (floats); ``joint_names``, ``servo_ids``,
        ``homes``, ``directions``, ``lower_limits``, ``upper_limits`` (one value per joint).
        Unknown keys and wrong lengths raise ParameterError naming them.
        """
        scalars = {f.name for f in fields(self) if f.name in ('pitch', 'sensor_height', 'gravity')}
        per_joint = {'joint_names': 'name', 'servo_ids': 'servo_id', 'homes': 'home_units',
                     'directions': 'direction', 'lower_limits': 'lower', 'upper_limits': 'upper'}
        unknown = set(values) - scalars - set(per_joint)
        if unknown:
            raise ParameterError(f'unknown robot parameter(s): {", ".join(sorted(unknown))}')
        joints = list(self.joints)
        for key, attr in per_joint.items():
            if key not in values:
                continue
            seq = list(values[key])
            if len(seq) != len(joints):
                raise ParameterError(
                    f'{key} has {len(seq)} values for {len(joints)} joints: {seq}')
            joints = [replace(j, **{attr: v}) for j, v in zip(joints, seq, strict=True)]
        changes: dict[str, Any] = {k: float(values[k]) for k in scalars if k in values}
        return replace(self, joints=tuple(joints), **changes)


def default_robot() -> RobotParameters:
    """The thesis' robot."""
    return RobotParameters()
