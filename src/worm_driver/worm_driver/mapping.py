"""
Servo units ↔ joint radians: ``angle = direction * (units - home) * 0.24°`` per joint.

Each joint has its servo ID, home units, direction and limits (the joint limits intersected with
the servo's 0..1000 range). Commands outside the limits are refused with the numbers in the
message, or clamped and logged as a warning when ``clamp`` is set. NaN is always refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import logging
import math

from worm_description.robot import default_robot, RAD_PER_UNIT, RobotParameters
from worm_driver.errors import CommandError, MappingError


__all__ = ['JointMap', 'JointMapping']

_log = logging.getLogger('worm_driver.mapping')


@dataclass(frozen=True)
class JointMap:
    """One joint's mapping: servo ID, home units, direction and limits [rad]."""

    name: str
    servo_id: int
    home: int
    direction: int
    lower: float
    upper: float

    def to_radians(self, units: float) -> float:
        """Joint angle [rad] of a servo position in units."""
        return self.direction * (units - self.home) * RAD_PER_UNIT

    def to_units(self, radians: float, clamp: bool = False) -> int:
        """Servo units for a joint angle; refuses NaN, refuses or clamps out-of-range values."""
        if not math.isfinite(radians):
            raise MappingError(f'{self.name}: position {radians} is not a finite number')
        if not self.lower - 1e-9 <= radians <= self.upper + 1e-9:
            if not clamp:
                raise MappingError(
                    f'{self.name}: position {radians:.4f} rad is outside '
                    f'[{self.lower:.4f}, {self.upper:.4f}] rad')
            clamped = min(max(radians, self.lower), self.upper)
            _log.warning('%s: position %.4f rad clamped to %.4f rad (limits [%.4f, %.4f])',
                         self.name, radians, clamped, self.lower, self.upper)
            radians = clamped
        units = self.home + self.direction * radians / RAD_PER_UNIT
        return min(max(int(round(units)), 0), 1000)


class JointMapping:
    """The mapping of every joint, in joint order (head first)."""

    def __init__(self, joints: Sequence[JointMap], clamp: bool = False) -> None:
        self.joints = tuple(joints)
        self.clamp = clamp
        self._by_name = {j.name: j for j in self.joints}
        self._by_id = {j.servo_id: j for j in self.joints}
        if len(self._by_name) != len(self.joints) or len(self._by_id) != len(self.joints):
            raise MappingError(
                f'joint names and servo IDs must be unique: '
                f'{[(j.name, j.servo_id) for j in self.joints]}')

    @classmethod
    def from_robot(cls, robot: RobotParameters | None = None, clamp: bool = False) -> JointMapping:
        """Mapping of ``robot`` (default: worm_description.robot's defaults)."""
        robot = robot or default_robot()
        maps = []
        for joint in robot.joints:
            lo, hi = joint.effective_limits(robot.servo)
            maps.append(JointMap(joint.name, joint.servo_id, joint.home_units, joint.direction,
                                 lo, hi))
        return cls(maps, clamp)

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names in order."""
        return tuple(j.name for j in self.joints)

    @property
    def ids(self) -> tuple[int, ...]:
        """Servo IDs in joint order."""
        return tuple(j.servo_id for j in self.joints)

    def joint(self, name: str) -> JointMap:
        """The mapping of joint ``name``; MappingError listing the known names."""
        try:
            return self._by_name[name]
        except KeyError:
            raise MappingError(
                f'unknown joint {name!r}; known: {", ".join(self.names)}') from None

    def by_id(self, servo_id: int) -> JointMap:
        """The mapping of the joint driven by ``servo_id``."""
        try:
            return self._by_id[servo_id]
        except KeyError:
            raise MappingError(f'no joint is driven by servo ID {servo_id}') from None

    def to_units(self, name: str, radians: float) -> int:
        """Servo units for joint ``name`` at ``radians`` (clamped only if ``clamp`` is set)."""
        return self.joint(name).to_units(radians, self.clamp)

    def to_radians(self, servo_id: int, units: float) -> float:
        """Joint angle [rad] for a position read from ``servo_id``."""
        return self.by_id(servo_id).to_radians(units)

    def targets(self, names: Sequence[str], positions: Sequence[object]) -> dict[int, int]:
        """
        Servo units by servo ID for a joint command; CommandError or MappingError naming the value.

        Names must be known and unique and as many as the positions, and name at least one joint;
        positions must be finite numbers inside the limits (or are clamped with ``clamp``).
        """
        if not names:  # would feed the watchdog and re-load unloaded servos without moving them
            raise CommandError('a joint command names no joint')
        if len(names) != len(positions):
            raise CommandError(f'{len(names)} joint names but {len(positions)} positions')
        if len(set(names)) != len(names):
            raise CommandError(f'joint names repeat: {list(names)}')
        out: dict[int, int] = {}
        for name, value in zip(names, positions, strict=True):
            if name not in self._by_name:
                raise CommandError(f'unknown joint {name!r}; known: {", ".join(self.names)}')
            try:
                angle = float(value)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                angle = math.nan
            if isinstance(value, bool) or not math.isfinite(angle):
                raise CommandError(f'{name}: position {value!r} is not a finite number')
            out[self._by_name[name].servo_id] = self.to_units(name, angle)
        return out
