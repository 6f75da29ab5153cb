"""
One virtual LX-16A servo: the state behind every command, advanced by an injected time ``now``.

Model (choices where the manufacturer is silent are marked *assumed*):

- Moves run at uniform speed over the commanded time but never faster than the rated speed
  (``worm_description.robot.ServoSpec.max_speed``); targets are clamped to the angle limits. A move
  starts from where the shaft is when it is commanded (MOVE_TIME_WRITE) or started (MOVE_START).
- POS_READ reports the position in the commanded frame; the shaft sits ``offset`` units away
  (``physical``). A move loads the motor (*assumed*); power-up is unloaded (manual: default 0).
- Temperature: first order towards ambient plus a heat that depends on load, motion and stall,
  time constant ``tau``; over the limit the servo alarms and unloads until 5 °C below it.
  Voltage: the supply minus a drop while moving or stalled; outside its limits: alarm, unload.
- EEPROM-like values (ID, saved offset, angle, voltage and temperature limits, LED settings)
  survive :meth:`VirtualServo.power_cycle`; RAM values (offset adjust, load, mode) do not.
- An unloaded shaft is limp: it falls at ``limp_rate`` units/s towards ``limp_rest`` (gravity;
  0 by default) and :meth:`VirtualServo.push` moves it (an external push); a loaded one holds.
- Writes with a field outside the protocol's range (a move over 30000 ms or past 1000 units)
  are ignored.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from worm_description.robot import RAD_PER_UNIT, ServoSpec
from worm_driver.protocol import Command, encode_frame, Frame, pack_params, ServoMode


__all__ = ['Eeprom', 'VirtualServo']

C = Command
_SPEC = ServoSpec()
#: Rated speed in position units per second.
MAX_UNITS_PER_S = _SPEC.max_speed / RAD_PER_UNIT


@dataclass
class Eeprom:
    """The values a servo keeps over a power cycle."""

    servo_id: int
    offset: int = 0
    angle_limits: tuple[int, int] = (0, 1000)
    vin_limits: tuple[int, int] = (4500, 12000)
    temp_max: int = int(_SPEC.temperature_max)
    led_off: int = 0
    led_error: int = 7


@dataclass
class VirtualServo:
    """State and command handling of one LX-16A; all times in seconds on the caller's clock."""

    eeprom: Eeprom
    position: float = 500.0
    now: float = 0.0
    supply_mv: int = 7400
    ambient: float = 25.0
    temperature: float = 25.0
    tau: float = 120.0
    stalled: bool = False
    loaded: bool = False
    mode: ServoMode = ServoMode.SERVO
    motor_speed: int = 0
    offset: int = 0
    alarm: bool = False
    last_move: tuple[int, int] = (0, 0)
    preset: tuple[int, int] = (0, 0)
    #: Time the last move started (the same for servos started by one broadcast).
    last_start: float | None = None
    #: Speed [units/s] at which an unloaded shaft falls towards ``limp_rest`` (gravity).
    limp_rate: float = 0.0
    limp_rest: float = 500.0
    _move: tuple[float, float, float, float] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.offset = self.eeprom.offset

    @classmethod
    def create(cls, servo_id: int, position: float = 500.0, now: float = 0.0) -> VirtualServo:
        """A factory-fresh servo with ID ``servo_id`` resting at ``position``."""
        return cls(Eeprom(servo_id), position=position, now=now, temperature=25.0)

    @property
    def id(self) -> int:
        """The servo's ID (saved)."""
        return self.eeprom.servo_id

    @property
    def physical(self) -> float:
        """Shaft position in units, offset included."""
        return self.position + self.offset

    @property
    def moving(self) -> bool:
        """True while a move is running (or motor mode turns)."""
        return self._move is not None or (self.mode is ServoMode.MOTOR and self.motor_speed != 0)

    @property
    def voltage_mv(self) -> int:
        """Input voltage under the present load [mV]."""
        drop = 300 if self.stalled and self.loaded else 100 if self.moving else 0
        return self.supply_mv - drop

    def advance(self, now: float) -> None:
        """Bring position and temperature up to time ``now``."""
        dt = max(0.0, now - self.now)
        self._advance_position(now, dt)
        heat = 0.0 if not self.loaded else 60.0 if self.stalled else 15.0 if self.moving else 5.0
        target = self.ambient + heat
        self.temperature = target + (self.temperature - target) * math.exp(-dt / self.tau)
        self.now = max(now, self.now)
        self._check_alarms()

    def push(self, units: float) -> None:
        """An external push: an unloaded shaft moves by ``units``; a loaded one holds."""
        if not self.loaded and not self.stalled:
            self.position += units

    def _advance_position(self, now: float, dt: float) -> None:
        if self.stalled or not self.loaded:
            self._move = None if not self.loaded else self._move
            if not self.loaded and not self.stalled and self.limp_rate > 0:
                gap = self.limp_rest - self.position
                self.position += math.copysign(min(abs(gap), self.limp_rate * dt), gap)
            return
        if self.mode is ServoMode.MOTOR:
            step = self.motor_speed / 1000 * MAX_UNITS_PER_S * dt
            self.position = (self.position + step) % 1500.0
            return
        if self._move is None:
            return
        start, target, t0, duration = self._move
        frac = 1.0 if duration <= 0 else min(1.0, (now - t0) / duration)
        self.position = start + (target - start) * frac
        if frac >= 1.0:
            self._move = None

    def _check_alarms(self) -> None:
        lo, hi = self.eeprom.vin_limits
        hot = self.temperature > self.eeprom.temp_max
        if hot or not lo <= self.voltage_mv <= hi:
            self.alarm = True
            self.loaded = False
            self._move = None
        elif self.alarm and self.temperature < self.eeprom.temp_max - 5:
            self.alarm = False

    def start_move(self, target: int, time_ms: int) -> None:
        """Begin a move to ``target`` from the present position (loads the motor)."""
        if self.alarm or self.mode is ServoMode.MOTOR:
            return
        lo, hi = self.eeprom.angle_limits
        goal = float(min(max(target, lo), hi))
        duration = max(time_ms / 1000.0, abs(goal - self.position) / MAX_UNITS_PER_S)
        self.loaded = True
        self.last_start = self.now
        self._move = (self.position, goal, self.now, duration)

    def stop(self) -> None:
        """Hold the present position."""
        self._move = None

    def power_cycle(self) -> None:
        """Lose RAM state, keep EEPROM."""
        self.offset = self.eeprom.offset
        self.loaded = False
        self.alarm = False
        self.mode = ServoMode.SERVO
        self.motor_speed = 0
        self._move = None

    def handle(self, frame: Frame, now: float) -> bytes | None:
        """Apply a request addressed to this servo (or broadcast); the reply frame, if any."""
        self.advance(now)
        handler = _WRITES.get(frame.command)
        if handler is not None:
            handler(self, frame.values(reply=False))
            return None
        values = self.reply_values(frame.command)
        if values is None:
            return None
        return encode_frame(self.id, frame.command, pack_params(frame.command, values, True))

    def reply_values(self, command: Command) -> tuple[int, ...] | None:
        """The fields this servo answers ``command`` with (None for writes)."""
        e = self.eeprom
        table: dict[Command, tuple[int, ...]] = {
            C.MOVE_TIME_READ: self.last_move, C.MOVE_TIME_WAIT_READ: self.preset,
            C.ID_READ: (e.servo_id,), C.ANGLE_OFFSET_READ: (self.offset,),
            C.ANGLE_LIMIT_READ: e.angle_limits, C.VIN_LIMIT_READ: e.vin_limits,
            C.TEMP_MAX_LIMIT_READ: (e.temp_max,),
            C.TEMP_READ: (min(255, max(0, int(round(self.temperature)))),),
            C.VIN_READ: (max(0, self.voltage_mv),),
            C.POS_READ: (int(round(self.position)),),
            C.OR_MOTOR_MODE_READ: (int(self.mode), 0, self.motor_speed),
            C.LOAD_OR_UNLOAD_READ: (int(self.loaded),), C.LED_CTRL_READ: (e.led_off,),
            C.LED_ERROR_READ: (e.led_error,),
        }
        return table.get(command)


def _valid_move(v: tuple[int, ...]) -> bool:
    return v[0] <= 1000 and v[1] <= _SPEC.move_time_max_ms


def _move_now(s: VirtualServo, v: tuple[int, ...]) -> None:
    if _valid_move(v):
        s.last_move = (v[0], v[1])
        s.start_move(v[0], v[1])


def _preset(s: VirtualServo, v: tuple[int, ...]) -> None:
    if _valid_move(v):
        s.preset = (v[0], v[1])


def _move_start(s: VirtualServo, v: tuple[int, ...]) -> None:
    s.start_move(*s.preset)


def _id_write(s: VirtualServo, v: tuple[int, ...]) -> None:
    if 0 <= v[0] <= 253:
        s.eeprom.servo_id = v[0]


def _offset_adjust(s: VirtualServo, v: tuple[int, ...]) -> None:
    if -125 <= v[0] <= 125:
        s.offset = v[0]


def _offset_write(s: VirtualServo, v: tuple[int, ...]) -> None:
    s.eeprom.offset = s.offset


def _angle_limits(s: VirtualServo, v: tuple[int, ...]) -> None:
    if 0 <= v[0] < v[1] <= 1000:
        s.eeprom.angle_limits = (v[0], v[1])


def _vin_limits(s: VirtualServo, v: tuple[int, ...]) -> None:
    if 4500 <= v[0] < v[1] <= 12000:
        s.eeprom.vin_limits = (v[0], v[1])


def _temp_max(s: VirtualServo, v: tuple[int, ...]) -> None:
    if 50 <= v[0] <= 100:
        s.eeprom.temp_max = v[0]


def _motor_mode(s: VirtualServo, v: tuple[int, ...]) -> None:
    if v[0] in (0, 1) and -1000 <= v[2] <= 1000:
        s.mode = ServoMode(v[0])
        s.motor_speed = v[2] if s.mode is ServoMode.MOTOR else 0
        s.stop()
        if s.mode is ServoMode.MOTOR and not s.alarm:
            s.loaded = True


def _load(s: VirtualServo, v: tuple[int, ...]) -> None:
    if v[0] in (0, 1):
        s.loaded = bool(v[0]) and not s.alarm
        s.stop()


def _led_ctrl(s: VirtualServo, v: tuple[int, ...]) -> None:
    if v[0] in (0, 1):
        s.eeprom.led_off = v[0]


def _led_error(s: VirtualServo, v: tuple[int, ...]) -> None:
    if 0 <= v[0] <= 7:
        s.eeprom.led_error = v[0]


_WRITES = {
    C.MOVE_TIME_WRITE: _move_now, C.MOVE_TIME_WAIT_WRITE: _preset, C.MOVE_START: _move_start,
    C.MOVE_STOP: lambda s, v: s.stop(), C.ID_WRITE: _id_write,
    C.ANGLE_OFFSET_ADJUST: _offset_adjust, C.ANGLE_OFFSET_WRITE: _offset_write,
    C.ANGLE_LIMIT_WRITE: _angle_limits, C.VIN_LIMIT_WRITE: _vin_limits,
    C.TEMP_MAX_LIMIT_WRITE: _temp_max, C.OR_MOTOR_MODE_WRITE: _motor_mode,
    C.LOAD_OR_UNLOAD_WRITE: _load, C.LED_CTRL_WRITE: _led_ctrl, C.LED_ERROR_WRITE: _led_error,
}
