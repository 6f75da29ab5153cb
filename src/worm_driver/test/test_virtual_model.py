import pytest

from worm_driver.errors import EmulatorError
from worm_driver.protocol import Command, encode_frame, Frame, pack_params, ServoMode
from worm_driver.virtual import parse_faults, VirtualServo
from worm_driver.virtual.faults import collide
from worm_driver.virtual.model import MAX_UNITS_PER_S


C = Command


def _send(servo: VirtualServo, command: Command, *values: int, now: float = 0.0) -> tuple:
    reply = servo.handle(Frame(servo.id, command, pack_params(command, values)), now)
    if reply is None:
        return ()
    return Frame(reply[2], Command(reply[4]), reply[5:-1]).values()


def test_move_is_uniform_over_the_commanded_time():
    s = VirtualServo.create(1, position=500)
    _send(s, C.MOVE_TIME_WRITE, 600, 1000)
    assert _send(s, C.POS_READ, now=0.25) == (525,)
    assert _send(s, C.POS_READ, now=0.5) == (550,)
    assert _send(s, C.POS_READ, now=2.0) == (600,)
    assert _send(s, C.MOVE_TIME_READ, now=2.0) == (600, 1000)


def test_move_is_never_faster_than_the_rated_speed():
    s = VirtualServo.create(1, position=0)
    _send(s, C.MOVE_TIME_WRITE, 1000, 0)
    t = 0.1
    assert _send(s, C.POS_READ, now=t)[0] == pytest.approx(MAX_UNITS_PER_S * t, abs=1)
    assert _send(s, C.POS_READ, now=1000 / MAX_UNITS_PER_S + 0.01) == (1000,)


def test_targets_are_clamped_to_the_angle_limits():
    s = VirtualServo.create(1, position=500)
    _send(s, C.ANGLE_LIMIT_WRITE, 300, 700)
    _send(s, C.MOVE_TIME_WRITE, 900, 0)
    assert _send(s, C.POS_READ, now=5.0) == (700,)


def test_preset_waits_for_move_start():
    s = VirtualServo.create(1, position=500)
    _send(s, C.MOVE_TIME_WAIT_WRITE, 600, 100)
    assert _send(s, C.POS_READ, now=1.0) == (500,)
    _send(s, C.MOVE_START, now=1.0)
    assert _send(s, C.POS_READ, now=1.05) == (550,)
    assert s.last_start == 1.0


def test_unload_stops_and_load_reads_back_with_the_protocol_flags():
    s = VirtualServo.create(1)
    assert _send(s, C.LOAD_OR_UNLOAD_READ) == (0,)
    _send(s, C.LOAD_OR_UNLOAD_WRITE, 1)
    assert _send(s, C.LOAD_OR_UNLOAD_READ) == (1,)
    _send(s, C.MOVE_TIME_WRITE, 900, 1000)
    _send(s, C.LOAD_OR_UNLOAD_WRITE, 0, now=0.5)
    assert _send(s, C.POS_READ, now=2.0) == (700,)


def test_offset_moves_the_shaft_not_the_reported_position():
    s = VirtualServo.create(1, position=500)
    _send(s, C.ANGLE_OFFSET_ADJUST, -125)
    assert _send(s, C.POS_READ) == (500,)
    assert s.physical == 375
    assert _send(s, C.ANGLE_OFFSET_READ) == (-125,)


def test_eeprom_values_survive_a_power_cycle_and_ram_values_do_not():
    s = VirtualServo.create(1)
    _send(s, C.ANGLE_OFFSET_ADJUST, 40)
    _send(s, C.ANGLE_OFFSET_WRITE)
    _send(s, C.ANGLE_OFFSET_ADJUST, 10)
    _send(s, C.ID_WRITE, 7)
    _send(s, C.LED_CTRL_WRITE, 1)
    _send(s, C.OR_MOTOR_MODE_WRITE, 1, 0, 300)
    s.power_cycle()
    assert (s.id, s.offset, s.eeprom.led_off, s.mode, s.loaded) == (
        7, 40, 1, ServoMode.SERVO, False)


def test_motor_mode_turns_continuously():
    s = VirtualServo.create(1, position=500)
    _send(s, C.OR_MOTOR_MODE_WRITE, 1, 0, 1000)
    assert _send(s, C.OR_MOTOR_MODE_READ) == (1, 0, 1000)
    assert _send(s, C.POS_READ, now=0.1)[0] == pytest.approx(500 + MAX_UNITS_PER_S * 0.1, abs=1)


def test_temperature_rises_under_stall_and_over_the_limit_the_servo_unloads():
    s = VirtualServo.create(1)
    _send(s, C.TEMP_MAX_LIMIT_WRITE, 60)
    _send(s, C.MOVE_TIME_WRITE, 900, 0)
    s.stalled = True
    temps = [_send(s, C.TEMP_READ, now=t)[0] for t in (0.0, 60.0, 600.0)]
    assert temps[0] < temps[1]
    assert s.alarm and not s.loaded
    _send(s, C.MOVE_TIME_WRITE, 100, 0, now=600.0)
    assert not s.loaded  # alarm: moves are ignored until it cools


def test_voltage_outside_the_servo_limits_raises_the_alarm():
    s = VirtualServo.create(1)
    _send(s, C.LOAD_OR_UNLOAD_WRITE, 1)
    s.supply_mv = 4000
    assert _send(s, C.VIN_READ, now=0.1) == (4000,)
    assert s.alarm and not s.loaded


def test_invalid_writes_are_ignored_as_the_servo_ignores_them():
    s = VirtualServo.create(1)
    _send(s, C.ANGLE_LIMIT_WRITE, 700, 300)
    _send(s, C.TEMP_MAX_LIMIT_WRITE, 120)
    assert s.eeprom.angle_limits == (0, 1000) and s.eeprom.temp_max == 85


def test_moves_outside_the_protocol_range_are_ignored():
    s = VirtualServo.create(1)
    _send(s, C.MOVE_TIME_WRITE, 600, 40000)
    _send(s, C.MOVE_TIME_WAIT_WRITE, 1001, 100)
    assert _send(s, C.MOVE_TIME_READ) == (0, 0) and _send(s, C.MOVE_TIME_WAIT_READ) == (0, 0)
    assert not s.moving and s.position == 500
    _send(s, C.MOVE_TIME_WRITE, 600, 30000)
    assert _send(s, C.MOVE_TIME_READ) == (600, 30000) and s.moving


def test_an_unloaded_servo_is_limp_and_a_loaded_one_holds():
    s = VirtualServo.create(1, position=700)
    s.limp_rate = 100.0
    _send(s, C.POS_READ, now=1.0)
    assert s.position == pytest.approx(600)  # fell 100 units in 1 s towards 500
    _send(s, C.POS_READ, now=5.0)
    assert s.position == pytest.approx(500)  # and rests there
    s.push(-40)
    assert s.position == pytest.approx(460)
    _send(s, C.LOAD_OR_UNLOAD_WRITE, 1, now=5.0)
    s.push(-40)
    _send(s, C.POS_READ, now=9.0)
    assert s.position == pytest.approx(460)


def test_fault_spec_parses_and_refuses_bad_items():
    f = parse_faults('drop=0.2,corrupt=0.1,delay=0.03,missing=3,duplicate=2+4,stall=5,seed=7,'
                     'silent=8+2')
    assert (f.drop, f.corrupt, f.delay, f.missing, f.duplicate, f.stall, f.seed) == (
        0.2, 0.1, 0.03, {3}, {2, 4}, {5}, 7)
    assert f.silent == {8, 2} and parse_faults('limp=250').limp == 250.0
    with pytest.raises(EmulatorError, match='fault limp=-1.0 units/s is outside'):
        parse_faults('limp=-1')
    with pytest.raises(EmulatorError, match='fault drop=1.5 is not a probability'):
        parse_faults('drop=1.5')
    with pytest.raises(EmulatorError, match="unknown fault 'jam'"):
        parse_faults('jam=1')
    with pytest.raises(EmulatorError, match=r'IDs \[300\] outside'):
        parse_faults('missing=300')
    with pytest.raises(EmulatorError, match="'x' is not name=value"):
        parse_faults('x')


def test_colliding_identical_replies_do_not_look_like_a_valid_frame():
    reply = encode_frame(2, C.ID_READ, b'\x02')
    assert collide(reply, reply) != reply
