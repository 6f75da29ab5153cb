"""
Motor (continuous-rotation) mode of the bus node: joint speeds [rad/s] to LX-16A speed values.

Pure. OR_MOTOR_MODE_WRITE takes a signed speed of −1000..1000; the virtual bus turns at
``speed / 1000`` of the rated speed (``ServoSpec.max_speed``), which the manufacturer does not
document: an *assumption* the conversion shares with the model. A joint's positive speed turns
its angle positive (the servo's direction sign applied). A speed of 0 puts the joint back in
position (servo) mode, holding where it is.
"""

from __future__ import annotations

from collections.abc import Sequence
import math

from worm_description.robot import ServoSpec
from worm_driver.errors import RequestError
from worm_driver.mapping import JointMapping


__all__ = ['FULL_SPEED', 'describe_speeds', 'motor_units']

#: OR_MOTOR_MODE_WRITE's speed value at the rated speed.
FULL_SPEED = 1000
_SPEC = ServoSpec()


def motor_units(mapping: JointMapping, speeds: Sequence[float], limit: float) -> dict[int, int]:
    """
    The speed value of every servo for joint ``speeds`` [rad/s], in joint order.

    RequestError names a wrong count, a value that is not finite or beyond ±``limit``.
    """
    names = mapping.names
    if len(speeds) != len(names):
        raise RequestError(f'motor_speeds has {len(speeds)} values for {len(names)} joints '
                           f'({", ".join(names)}): {list(speeds)}')
    out = {}
    for joint, speed in zip(mapping.joints, speeds, strict=True):
        value = float(speed)
        if not math.isfinite(value) or abs(value) > limit:
            raise RequestError(f'motor_speeds: {joint.name} = {value} rad/s is outside '
                               f'±{limit:g} rad/s (motor_speed_max)')
        raw = round(joint.direction * value / _SPEC.max_speed * FULL_SPEED)
        out[joint.servo_id] = max(-FULL_SPEED, min(FULL_SPEED, raw))
    return out


def describe_speeds(mapping: JointMapping, units: dict[int, int],
                    speeds: Sequence[float]) -> str:
    """One line: the joints turning, their speeds and speed values, or that none is."""
    turning = [f'{j.name} {float(v):+.3f} rad/s (speed {units[j.servo_id]})'
               for j, v in zip(mapping.joints, speeds, strict=True) if units[j.servo_id]]
    if not turning:
        return 'motor mode off: every joint in position mode'
    return 'motor mode: ' + ', '.join(turning)
