"""
The LX-16A servo API over a :class:`~worm_driver.transport.Bus`: every command, arguments checked.

Positions are servo units (0..1000 = 0..240 degrees, reads may be negative), times milliseconds,
voltages millivolts, temperatures degrees Celsius. The protocol's inverted flags are hidden:
``set_loaded(True)`` sends 1 (load), ``set_led(True)`` sends 0 (LED on).
"""

from __future__ import annotations

from dataclasses import dataclass

from worm_driver.errors import (
    BusError,
    DuplicateIdError,
    ProtocolError,
    ServoNotFoundError,
)
from worm_driver.protocol import BROADCAST_ID, Command, FaultFlag, MAX_ID, ServoMode
from worm_driver.transport import Bus


__all__ = ['MotorMode', 'Servo', 'move_start_all', 'set_id', 'stop_all']

C = Command


def _check(name: str, value: int, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ProtocolError(f'{name} {value!r} is outside {lo}..{hi}')
    return value


@dataclass(frozen=True)
class MotorMode:
    """OR_MOTOR_MODE fields: servo or motor mode and, in motor mode, the speed (-1000..1000)."""

    mode: ServoMode
    speed: int


class Servo:
    """One servo ID on a bus (254 addresses every servo; reads then need a single servo)."""

    def __init__(self, bus: Bus, servo_id: int) -> None:
        self.bus = bus
        self.id = _check('servo ID', servo_id, 0, BROADCAST_ID)

    def __repr__(self) -> str:
        return f'Servo({self.id})'

    # Moves.
    def move(self, position: int, time_ms: int = 0) -> None:
        """Move now to ``position`` (0..1000) at uniform speed over ``time_ms`` (0..30000)."""
        self.bus.write(self.id, C.MOVE_TIME_WRITE, *self._move_args(position, time_ms))

    def preset_move(self, position: int, time_ms: int = 0) -> None:
        """Store a move that starts on MOVE_START (to this ID or broadcast)."""
        self.bus.write(self.id, C.MOVE_TIME_WAIT_WRITE, *self._move_args(position, time_ms))

    def start(self) -> None:
        """Run the preset move."""
        self.bus.write(self.id, C.MOVE_START)

    def stop(self) -> None:
        """Stop at the current angle."""
        self.bus.write(self.id, C.MOVE_STOP)

    def read_move(self) -> tuple[int, int]:
        """(position, time_ms) of the last MOVE_TIME_WRITE."""
        pos, ms = self.bus.read(self.id, C.MOVE_TIME_READ)
        return pos, ms

    def read_preset(self) -> tuple[int, int]:
        """(position, time_ms) of the stored preset move."""
        pos, ms = self.bus.read(self.id, C.MOVE_TIME_WAIT_READ)
        return pos, ms

    # Reads of state.
    def position(self) -> int:
        """Current position in units (signed: may be slightly below 0)."""
        return self.bus.read(self.id, C.POS_READ)[0]

    def voltage(self) -> int:
        """Input voltage [mV]."""
        return self.bus.read(self.id, C.VIN_READ)[0]

    def temperature(self) -> int:
        """Internal temperature [°C]."""
        return self.bus.read(self.id, C.TEMP_READ)[0]

    def read_id(self) -> int:
        """The ID the servo answers with."""
        return self.bus.read(self.id, C.ID_READ)[0]

    # Settings.
    def write_id(self, new_id: int) -> None:
        """Renumber this servo (saved). Prefer :func:`set_id`, which checks the bus first."""
        self.bus.write(self.id, C.ID_WRITE, _check('new servo ID', new_id, 0, MAX_ID))

    def adjust_offset(self, offset: int) -> None:
        """Set the angle offset (-125..125 units = ±30°) now; not saved."""
        self.bus.write(self.id, C.ANGLE_OFFSET_ADJUST, _check('angle offset', offset, -125, 125))

    def save_offset(self) -> None:
        """Save the current angle offset."""
        self.bus.write(self.id, C.ANGLE_OFFSET_WRITE)

    def offset(self) -> int:
        """Angle offset (-125..125 units)."""
        return self.bus.read(self.id, C.ANGLE_OFFSET_READ)[0]

    def set_angle_limits(self, lower: int, upper: int) -> None:
        """Angle limits in units (0 <= lower < upper <= 1000), saved."""
        _check('lower angle limit', lower, 0, 999)
        _check('upper angle limit', upper, lower + 1, 1000)
        self.bus.write(self.id, C.ANGLE_LIMIT_WRITE, lower, upper)

    def angle_limits(self) -> tuple[int, int]:
        """(lower, upper) angle limits in units."""
        lo, hi = self.bus.read(self.id, C.ANGLE_LIMIT_READ)
        return lo, hi

    def set_voltage_limits(self, lower: int, upper: int) -> None:
        """Input voltage limits [mV] (4500 <= lower < upper <= 12000), saved."""
        _check('lower voltage limit [mV]', lower, 4500, 11999)
        _check('upper voltage limit [mV]', upper, lower + 1, 12000)
        self.bus.write(self.id, C.VIN_LIMIT_WRITE, lower, upper)

    def voltage_limits(self) -> tuple[int, int]:
        """(lower, upper) voltage limits [mV]."""
        lo, hi = self.bus.read(self.id, C.VIN_LIMIT_READ)
        return lo, hi

    def set_temperature_limit(self, celsius: int) -> None:
        """Over-temperature limit (50..100 °C), saved."""
        self.bus.write(self.id, C.TEMP_MAX_LIMIT_WRITE,
                       _check('temperature limit [°C]', celsius, 50, 100))

    def temperature_limit(self) -> int:
        """Over-temperature limit [°C]."""
        return self.bus.read(self.id, C.TEMP_MAX_LIMIT_READ)[0]

    def set_motor_mode(self, speed: int) -> None:
        """Continuous rotation at ``speed`` (-1000..1000); not saved."""
        self.bus.write(self.id, C.OR_MOTOR_MODE_WRITE, int(ServoMode.MOTOR), 0,
                       _check('motor speed', speed, -1000, 1000))

    def set_servo_mode(self) -> None:
        """Back to position (servo) mode."""
        self.bus.write(self.id, C.OR_MOTOR_MODE_WRITE, int(ServoMode.SERVO), 0, 0)

    def motor_mode(self) -> MotorMode:
        """Mode and motor speed."""
        mode, _, speed = self.bus.read(self.id, C.OR_MOTOR_MODE_READ)
        return MotorMode(ServoMode(mode) if mode in (0, 1) else ServoMode.SERVO, speed)

    def set_loaded(self, loaded: bool) -> None:
        """Torque on (load, sends 1) or off (unload, sends 0)."""
        self.bus.write(self.id, C.LOAD_OR_UNLOAD_WRITE, 1 if loaded else 0)

    def is_loaded(self) -> bool:
        """True if the motor holds torque."""
        return self.bus.read(self.id, C.LOAD_OR_UNLOAD_READ)[0] == 1

    def set_led(self, on: bool) -> None:
        """LED on (sends 0) or off (sends 1); saved."""
        self.bus.write(self.id, C.LED_CTRL_WRITE, 0 if on else 1)

    def led_on(self) -> bool:
        """True if the LED is on."""
        return self.bus.read(self.id, C.LED_CTRL_READ)[0] == 0

    def set_fault_mask(self, mask: FaultFlag) -> None:
        """Which faults flash the LED (bits: over-temperature, voltage, locked rotor)."""
        self.bus.write(self.id, C.LED_ERROR_WRITE, _check('fault mask', int(mask), 0, 7))

    def fault_mask(self) -> FaultFlag:
        """The LED_ERROR mask."""
        return FaultFlag(self.bus.read(self.id, C.LED_ERROR_READ)[0] & 7)

    @staticmethod
    def _move_args(position: int, time_ms: int) -> tuple[int, int]:
        return _check('position', position, 0, 1000), _check('move time [ms]', time_ms, 0, 30000)


def move_start_all(bus: Bus) -> None:
    """Broadcast MOVE_START: every servo runs its preset move at the same instant."""
    bus.write(BROADCAST_ID, C.MOVE_START)


def stop_all(bus: Bus) -> None:
    """Broadcast MOVE_STOP."""
    bus.write(BROADCAST_ID, C.MOVE_STOP)


def set_id(bus: Bus, new_id: int, window: float = 0.05) -> int:
    """
    Give the one servo on the bus ``new_id``; returns its old ID.

    Refuses (DuplicateIdError) unless exactly one valid reply and no corrupt frame answer a
    broadcast ID_READ, since ID_WRITE would renumber every servo that hears it.
    """
    _check('new servo ID', new_id, 0, MAX_ID)
    heard = bus.collect(BROADCAST_ID, C.ID_READ, window)
    if len(heard.frames) != 1 or heard.corrupt or heard.stray_bytes:
        raise DuplicateIdError(
            f'set-id needs exactly one servo on the bus; {len(heard.frames)} answered, '
            f'{heard.corrupt} corrupt frame(s) and {heard.stray_bytes} stray byte(s) were heard')
    old = heard.frames[0].servo_id
    Servo(bus, old).write_id(new_id)
    try:
        got = Servo(bus, new_id).read_id()
    except BusError as err:
        raise ServoNotFoundError(f'servo {old} renumbered to {new_id} does not answer') from err
    if got != new_id:
        raise DuplicateIdError(f'servo {old} was told ID {new_id} but answers as {got}')
    return old
