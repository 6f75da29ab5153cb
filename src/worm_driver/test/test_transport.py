
from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from worm_driver.errors import (
    BusError,
    CorruptReplyError,
    DriverConfigError,
    DuplicateIdError,
    PortError,
    ProtocolError,
    ServoNotFoundError,
)
from worm_driver.protocol import BROADCAST_ID, Command, FaultFlag, ServoMode
from worm_driver.registers import read_registers
from worm_driver.scan import scan
from worm_driver.servo import move_start_all, Servo, set_id, stop_all
from worm_driver.transport import Bus, BusSettings, EchoMode
from worm_driver.virtual import Faults


def test_every_read_command_gets_the_virtual_servo_state(make_bus):
    bus, vbus = make_bus()
    regs = read_registers(Servo(bus, 3))
    assert regs.id == 3
    assert regs.position == vbus.servo(3).position == 548
    assert (regs.voltage, regs.temperature, regs.temperature_limit) == (7400, 25, 85)
    assert (regs.angle_limits, regs.voltage_limits, regs.offset) == ((0, 1000), (4500, 12000), 0)
    assert (regs.mode, regs.motor_speed, regs.loaded, regs.led_on) == (0, 0, False, True)
    assert regs.fault_mask == 7
    assert bus.counters.replies == 14 and bus.counters.timeouts == 0


def test_every_write_command_changes_the_virtual_servo_and_reads_back(make_bus):
    bus, vbus = make_bus()
    s = Servo(bus, 2)
    s.set_angle_limits(100, 900)
    s.set_voltage_limits(5000, 11000)
    s.set_temperature_limit(70)
    s.adjust_offset(-20)
    s.save_offset()
    s.set_led(False)
    s.set_fault_mask(FaultFlag.OVER_TEMPERATURE | FaultFlag.LOCKED_ROTOR)
    s.set_loaded(True)
    assert s.angle_limits() == (100, 900)
    assert s.voltage_limits() == (5000, 11000)
    assert s.temperature_limit() == 70
    assert s.offset() == -20 and vbus.servo(2).eeprom.offset == -20
    assert not s.led_on()
    assert s.fault_mask() == FaultFlag.OVER_TEMPERATURE | FaultFlag.LOCKED_ROTOR
    assert s.is_loaded()
    s.set_loaded(False)
    assert not s.is_loaded()
    s.set_motor_mode(-500)
    assert s.motor_mode().mode is ServoMode.MOTOR and s.motor_mode().speed == -500
    s.set_servo_mode()
    assert s.motor_mode().mode is ServoMode.SERVO


def test_immediate_move_runs_at_uniform_speed_to_the_target(make_bus, wait_for):
    bus, vbus = make_bus()
    s = Servo(bus, 1)
    s.move(598, 200)
    assert s.read_move() == (598, 200)
    assert wait_for(lambda: 520 < s.position() < 580, timeout=0.3)
    assert wait_for(lambda: s.position() == 598, timeout=1.0)


def test_preset_moves_start_together_on_broadcast_move_start(make_bus, wait_for):
    bus, vbus = make_bus()
    for sid in (1, 2, 3):
        Servo(bus, sid).preset_move(500, 100)
    assert Servo(bus, 2).read_preset() == (500, 100)
    # nothing moves before MOVE_START: no move runs, and a read finds the servo where it was
    assert not any(vbus.servo(i).moving for i in (1, 2, 3))
    assert Servo(bus, 2).position() == 415
    move_start_all(bus)
    assert wait_for(lambda: all(Servo(bus, i).position() == 500 for i in (1, 2, 3)))
    starts = {vbus.servo(i).last_start for i in (1, 2, 3)}
    assert len(starts) == 1


def test_move_stop_holds_the_current_angle(make_bus, wait_for):
    bus, vbus = make_bus()
    s = Servo(bus, 1)
    s.move(998, 2000)
    assert wait_for(lambda: s.position() > 510)
    stop_all(bus)
    held = s.position()  # read after the broadcast: the stop has been handled
    assert not vbus.servo(1).moving  # no move runs: the shaft holds
    assert abs(s.position() - held) <= 1 and held < 998


def test_broadcast_reads_other_than_id_read_are_refused_and_writes_get_no_reply(make_bus):
    bus, _ = make_bus()
    with pytest.raises(BusError, match='POS_READ to the broadcast ID gets no reply'):
        bus.read(BROADCAST_ID, Command.POS_READ)
    with pytest.raises(BusError, match='MOVE_START gets no reply'):
        bus.read(1, Command.MOVE_START)
    bus.write(BROADCAST_ID, Command.LOAD_OR_UNLOAD_WRITE, 1)
    assert Servo(bus, 5).is_loaded()


def test_servo_api_refuses_out_of_range_arguments(make_bus):
    bus, _ = make_bus()
    s = Servo(bus, 1)
    with pytest.raises(ProtocolError, match='position 1001 is outside 0..1000'):
        s.move(1001, 0)
    with pytest.raises(ProtocolError, match=r'move time \[ms\] 30001'):
        s.move(500, 30001)
    with pytest.raises(ProtocolError, match='upper angle limit 100 is outside 201..1000'):
        s.set_angle_limits(200, 100)
    with pytest.raises(ProtocolError, match='angle offset 126'):
        s.adjust_offset(126)
    with pytest.raises(ProtocolError, match='motor speed -1001'):
        s.set_motor_mode(-1001)


def test_missing_servo_raises_servo_not_found_after_every_retry(make_bus):
    bus, _ = make_bus(timeout=0.01, retries=2, ids=(1, 2))
    with pytest.raises(ServoNotFoundError, match=r'servo 7: no reply to POS_READ in 3 attempt'):
        Servo(bus, 7).position()
    assert (bus.counters.not_found, bus.counters.retries, bus.counters.timeouts) == (1, 2, 3)


def test_missing_fault_hides_a_servo_at_run_time(make_bus):
    # 50 ms: a loaded host can take over 10 ms to answer the read that must succeed
    bus, vbus = make_bus(timeout=0.05, retries=0)
    assert Servo(bus, 4).position() == 476
    vbus.faults.missing.add(4)
    with pytest.raises(ServoNotFoundError):
        Servo(bus, 4).position()
    vbus.faults.missing.clear()
    assert Servo(bus, 4).position() == 476


def test_dropped_replies_are_recovered_by_retries_and_counted(make_bus):
    bus, _ = make_bus(timeout=0.01, retries=5, faults=Faults(drop=0.5, seed=3))
    assert all(Servo(bus, 1).position() == 498 for _ in range(20))
    assert bus.counters.retries > 0 and bus.counters.not_found == 0


def test_corrupt_replies_are_counted_as_checksum_errors(make_bus):
    bus, _ = make_bus(timeout=0.01, retries=0, faults=Faults(corrupt=1.0, seed=1))
    with pytest.raises(CorruptReplyError, match='1 corrupt frame'):
        Servo(bus, 1).position()
    assert bus.counters.checksum_errors + bus.counters.frame_errors >= 1


def test_delayed_replies_beyond_the_timeout_fail_and_within_it_succeed(make_bus):
    bus, vbus = make_bus(timeout=0.01, retries=0, faults=Faults(delay=0.03))
    with pytest.raises(ServoNotFoundError):
        Servo(bus, 1).position()
    assert Servo(bus, 1).bus.read(1, Command.POS_READ, timeout=0.1) == (498,)


def test_two_servos_on_one_id_collide_and_are_flagged_by_scan(make_bus):
    bus, _ = make_bus(timeout=0.01, retries=0, ids=(1, 2, 3), faults=Faults(duplicate={2}))
    with pytest.raises(CorruptReplyError, match='two servos on one ID'):
        Servo(bus, 2).position()
    result = scan(bus, range(0, 6), timeout=0.01)
    # colliding replies are never valid: no valid reply on every attempt, not a "duplicate"
    assert result.present == (1, 3) and result.garbled == (2,) and result.duplicates == ()


def test_stalled_servo_does_not_move_and_heats(make_bus):
    bus, vbus = make_bus(faults=Faults(stall={1}))
    s = Servo(bus, 1)
    s.move(700, 0)
    assert s.read_move() == (700, 0)  # the move was taken
    servo = vbus.servo(1)
    servo.advance(servo.now + 1.0)  # a second of model time
    assert s.position() == 498
    vbus.servo(1).temperature = 80.0
    vbus.servo(1).advance(vbus.servo(1).now + 60.0)
    assert s.temperature() > 80


def test_set_id_refuses_unless_exactly_one_servo_answers(make_bus):
    bus, vbus = make_bus(ids=(1, 2))
    with pytest.raises(DuplicateIdError, match='exactly one servo'):
        set_id(bus, 9)
    assert {s.id for s in vbus.servos} == {1, 2}


def test_set_id_renumbers_the_only_servo(make_bus):
    bus, vbus = make_bus(ids=(1,))
    assert set_id(bus, 9) == 1
    assert vbus.servos[0].id == 9 and Servo(bus, 9).read_id() == 9


@pytest.mark.parametrize('mode', [EchoMode.ON, EchoMode.AUTO])
def test_echoed_requests_are_dropped_when_echo_is_on_or_auto(make_bus, mode):
    bus, _ = make_bus(mode=mode, echo=True, retries=0)
    s = Servo(bus, 1)
    assert s.position() == 498
    assert bus.counters.echoes == 1
    s.set_loaded(True)
    assert s.is_loaded()
    assert bus.counters.timeouts == 0 and bus.counters.unexpected == 0


def test_writes_wait_for_their_echo_only_in_echo_on_mode(make_bus):
    bus, _ = make_bus(mode=EchoMode.ON, echo=True)
    Servo(bus, 1).set_loaded(True)
    assert (bus.counters.echoes, bus.counters.missing_echoes) == (1, 0)
    quiet, _ = make_bus(mode=EchoMode.ON, echo=False, timeout=0.01)
    Servo(quiet, 1).set_loaded(True)
    assert quiet.counters.missing_echoes == 1


def test_echo_off_mode_on_an_echoing_line_finds_the_reply_and_names_the_echo(make_bus):
    bus, _ = make_bus(mode=EchoMode.OFF, echo=True, retries=0, ids=(1, 2))
    assert Servo(bus, 1).position() == 498
    assert bus.counters.stray_echoes == 1 and bus.counters.frame_errors == 0
    with pytest.raises(ServoNotFoundError, match=r'no reply .*the adapter echoes; set echo on'):
        Servo(bus, 6).position()
    result = scan(bus, range(0, 7), timeout=0.01, retries=0)
    assert result.present == (1, 2) and result.flagged == ()


@pytest.mark.parametrize('mode', [EchoMode.ON, EchoMode.AUTO])
def test_an_unanswered_read_on_an_echoing_line_is_no_reply_not_incomplete(make_bus, mode):
    bus, _ = make_bus(mode=mode, echo=True, retries=0, timeout=0.01)
    with pytest.raises(ServoNotFoundError, match='servo 6: no reply to POS_READ'):
        bus.transact(6, Command.POS_READ)


def test_echo_auto_mode_works_without_echo(make_bus):
    bus, _ = make_bus(mode=EchoMode.AUTO, echo=False, retries=0)
    assert Servo(bus, 1).position() == 498 and bus.counters.echoes == 0


def test_unplugged_port_raises_port_error(make_bus):
    bus, vbus = make_bus()
    assert Servo(bus, 1).position() == 498
    vbus.unplug()
    with pytest.raises(PortError, match='failed'):
        Servo(bus, 1).position()
    assert bus.counters.port_errors == 1
    vbus.replug()
    assert vbus.link.exists() and vbus.replugs == 1


def test_bus_settings_refuse_unbounded_timeouts_and_retries():
    with pytest.raises(DriverConfigError, match='bus timeout 0 s'):
        BusSettings(timeout=0)
    with pytest.raises(DriverConfigError, match='bus retries 11'):
        BusSettings(retries=11)
    with pytest.raises(ValueError, match="'sometimes' is not a valid EchoMode"):
        BusSettings(echo='sometimes')


class _DeadPort:
    timeout = 0.01

    def write(self, data: bytes) -> int:
        raise OSError(5, 'Input/output error')

    def read(self, size: int = 1) -> bytes:
        return b''


def test_bus_turns_transport_os_errors_into_port_errors():
    bus = Bus(_DeadPort())
    with pytest.raises(PortError, match='Input/output error'):
        bus.write(1, Command.MOVE_STOP)


@pytest.mark.parametrize('echo', [False, True])
def test_write_many_sends_frames_back_to_back_and_drops_their_echoes(make_bus, wait_for, echo):
    bus, vbus = make_bus(mode=EchoMode.ON if echo else EchoMode.AUTO, echo=echo)
    bus.write_many([(1, Command.MOVE_TIME_WAIT_WRITE, (600, 0)),
                    (2, Command.MOVE_TIME_WAIT_WRITE, (500, 0)),
                    (BROADCAST_ID, Command.MOVE_START, ())])
    assert bus.counters.writes == 3
    assert (bus.counters.echoes, bus.counters.missing_echoes) == ((3, 0) if echo else (0, 0))
    assert wait_for(lambda: vbus.servo(1).last_start is not None
                    and vbus.servo(1).last_start == vbus.servo(2).last_start)
    assert Servo(bus, 1).read_preset() == (600, 0) and Servo(bus, 2).position() in range(415, 501)


class _NoisyPort:
    """A transport that answers POS_READ for servo 1 with 500 units, wrapped in noise."""

    def __init__(self, before: bytes, after: bytes, drop: bool) -> None:
        self.timeout: float | None = 0.001
        self._out = b''
        self._noise = (before, after, drop)

    def write(self, data: bytes) -> int:
        before, after, drop = self._noise
        reply = b'' if drop else bytes.fromhex('55 55 01 05 1C F4 01 E8')
        self._out += before + reply + after
        return len(data)

    def read(self, size: int = 1) -> bytes:
        data, self._out = self._out[:size], self._out[size:]
        return data

    def reset_input_buffer(self) -> None:
        self._out = b''


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=30), st.binary(max_size=30), st.booleans())
def test_bus_returns_the_reply_or_a_typed_error_whatever_the_noise(before, after, drop):
    bus = Bus(_NoisyPort(before, after, drop), BusSettings(timeout=0.001, retries=0))
    try:
        assert bus.read(1, Command.POS_READ) == (500,)
    except BusError:
        assert drop or before  # only noise before the reply can spoil it
