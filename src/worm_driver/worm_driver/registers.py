"""Every register of one servo for ``worm bus read``, each read on its own with its own error."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from worm_driver.errors import BusError
from worm_driver.servo import Servo


__all__ = ['ServoRegisters', 'read_registers']


@dataclass(frozen=True)
class ServoRegisters:
    """
    Everything a servo reports, each register read on its own (for ``worm bus read``).

    A register that failed is None here and its error is in ``errors`` (name → message), so one
    unanswered register (MOVE_TIME_WAIT_READ on some clones) does not hide the others.
    """

    id: int | None = None
    position: int | None = None
    move: tuple[int, int] | None = None
    preset: tuple[int, int] | None = None
    offset: int | None = None
    angle_limits: tuple[int, int] | None = None
    voltage: int | None = None
    voltage_limits: tuple[int, int] | None = None
    temperature: int | None = None
    temperature_limit: int | None = None
    mode: int | None = None
    motor_speed: int | None = None
    loaded: bool | None = None
    led_on: bool | None = None
    fault_mask: int | None = None
    errors: dict[str, str] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """Plain dict (JSON-friendly): the registers, then ``errors``."""
        return asdict(self)


def _motor(servo: Servo) -> tuple[int, int]:
    motor = servo.motor_mode()
    return int(motor.mode), motor.speed


#: What ``read_registers`` reads: field names and the read that fills them.
_REGISTERS: tuple[tuple[tuple[str, ...], Callable[[Servo], Any]], ...] = (
    (('id',), Servo.read_id), (('position',), Servo.position), (('move',), Servo.read_move),
    (('preset',), Servo.read_preset), (('offset',), Servo.offset),
    (('angle_limits',), Servo.angle_limits), (('voltage',), Servo.voltage),
    (('voltage_limits',), Servo.voltage_limits), (('temperature',), Servo.temperature),
    (('temperature_limit',), Servo.temperature_limit), (('mode', 'motor_speed'), _motor),
    (('loaded',), Servo.is_loaded), (('led_on',), Servo.led_on),
    (('fault_mask',), lambda s: int(s.fault_mask())),
)


def read_registers(servo: Servo) -> ServoRegisters:
    """Read every register of one servo; each failure is kept with its register."""
    values: dict[str, Any] = {}
    errors: dict[str, str] = {}
    for names, read in _REGISTERS:
        try:
            value = read(servo)
        except BusError as err:
            errors.update((name, str(err)) for name in names)
            continue
        values.update(zip(names, value if len(names) > 1 else (value,), strict=True))
    return ServoRegisters(**values, errors=errors)
