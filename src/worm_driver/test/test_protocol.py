import math

import pytest

from worm_driver.errors import ChecksumError, FrameError, ImplausibleReplyError, ProtocolError
from worm_driver.protocol import (
    BROADCAST_ID,
    check_plausible,
    checksum,
    Command,
    decode_frame,
    degrees_to_units,
    encode_frame,
    Frame,
    is_read,
    millivolts_to_volts,
    offset_to_degrees,
    pack_params,
    radians_to_units,
    reply_length,
    request_length,
    seconds_to_ms,
    units_to_degrees,
    units_to_radians,
    wire_time,
)


C = Command


def _hex(s: str) -> bytes:
    return bytes.fromhex(s)


@pytest.mark.parametrize(('servo_id', 'command', 'values', 'wire'), [
    (1, C.POS_READ, (), '55 55 01 03 1C DF'),
    (1, C.VIN_READ, (), '55 55 01 03 1B E0'),
    (BROADCAST_ID, C.ID_READ, (), '55 55 FE 03 0E F0'),
    (1, C.MOVE_TIME_WRITE, (500, 1000), '55 55 01 07 01 F4 01 E8 03 16'),
    (1, C.OR_MOTOR_MODE_WRITE, (1, 0, -500), '55 55 01 07 1D 01 00 0C FE CF'),
    (1, C.ANGLE_OFFSET_ADJUST, (-125,), '55 55 01 04 11 83 66'),
    (1, C.LOAD_OR_UNLOAD_WRITE, (1,), '55 55 01 04 1F 01 DA'),
])
def test_requests_encode_to_the_reference_vectors(servo_id, command, values, wire):
    assert encode_frame(servo_id, command, pack_params(command, values)) == _hex(wire)
    frame = decode_frame(_hex(wire))
    assert frame == Frame(servo_id, command, pack_params(command, values))
    assert frame.values(reply=False) == values


@pytest.mark.parametrize(('command', 'wire', 'values'), [
    (C.POS_READ, '55 55 01 05 1C F4 01 E8', (500,)),
    (C.VIN_READ, '55 55 01 05 1B E8 1C DA', (7400,)),
    (C.ID_READ, '55 55 01 04 0E 01 EB', (1,)),
    (C.POS_READ, '55 55 01 05 1C F4 FF EA', (-12,)),
])
def test_replies_decode_to_the_reference_values(command, wire, values):
    frame = decode_frame(_hex(wire))
    assert (frame.servo_id, frame.command, frame.values()) == (1, command, values)
    assert encode_frame(1, command, pack_params(command, values, reply=True)) == _hex(wire)


def test_checksum_excludes_the_header_and_is_the_inverted_low_byte():
    assert checksum(bytes((1, 3, 28))) == 0xDF
    body = bytes((0xFE, 7, 1, 0xFF, 0xFF, 0xFF, 0xFF))
    assert checksum(body) == (~(0xFE + 7 + 1 + 4 * 0xFF)) & 0xFF


def test_position_reply_is_signed_and_move_fields_unsigned():
    assert decode_frame(encode_frame(1, C.POS_READ, b'\xff\xff')).values() == (-1,)
    assert decode_frame(encode_frame(1, C.MOVE_TIME_READ, b'\xff\xff\x30\x75')).values() == (
        65535, 30000)


def test_lengths_follow_each_command_layout():
    assert request_length(C.MOVE_TIME_WRITE) == 7
    assert request_length(C.POS_READ) == 3
    assert reply_length(C.POS_READ) == 5
    assert reply_length(C.ANGLE_OFFSET_READ) == 4
    assert reply_length(C.OR_MOTOR_MODE_READ) == 7
    assert {c for c in Command if is_read(c)} == {
        C.MOVE_TIME_READ, C.MOVE_TIME_WAIT_READ, C.ID_READ, C.ANGLE_OFFSET_READ,
        C.ANGLE_LIMIT_READ, C.VIN_LIMIT_READ, C.TEMP_MAX_LIMIT_READ, C.TEMP_READ, C.VIN_READ,
        C.POS_READ, C.OR_MOTOR_MODE_READ, C.LOAD_OR_UNLOAD_READ, C.LED_CTRL_READ,
        C.LED_ERROR_READ}


def test_every_defined_command_number_is_in_the_enum():
    assert sorted(int(c) for c in Command) == [
        1, 2, 7, 8, 11, 12, 13, 14, *range(17, 37)]


def test_decode_refuses_a_bad_checksum_naming_both_values():
    with pytest.raises(ChecksumError, match='checksum 0xe0 should be 0xdf'):
        decode_frame(_hex('55 55 01 03 1C E0'))


@pytest.mark.parametrize(('wire', 'match'), [
    ('55 54 01 03 1C DF', 'not a frame'),
    ('55 55 01 04 1C DF', 'Length byte 4'),
    ('55 55 01 03 05 F6', 'unknown command 5'),
])
def test_decode_refuses_malformed_frames(wire, match):
    with pytest.raises(FrameError, match=match):
        decode_frame(_hex(wire))


def _frame(servo_id: int, number: int, params: bytes) -> bytes:
    body = bytes((servo_id, len(params) + 3, number)) + params
    return b'\x55\x55' + body + bytes((checksum(body),))


@pytest.mark.parametrize(('wire', 'reply', 'match'), [
    (_frame(255, 28, b'\xf4\x01'), None, 'servo ID 255 is outside 0..254'),
    (_frame(1, 28, b'\xf4\x01\x00\x00'), None, r'Length 7 is wrong for POS_READ \(allowed'),
    (_frame(1, 28, b''), True, r'Length 3 is wrong for POS_READ \(allowed \[5\]'),
    (_frame(1, 1, b'\xf4\x01'), None, r'Length 5 is wrong for MOVE_TIME_WRITE'),
])
def test_decode_refuses_id_255_and_lengths_wrong_for_the_command(wire, reply, match):
    with pytest.raises(FrameError, match=match):
        decode_frame(wire, reply)


def test_decode_accepts_both_directions_unless_told_one():
    assert decode_frame(_frame(1, 28, b''), reply=False) == Frame(1, C.POS_READ)
    assert decode_frame(_frame(254, 14, b'')).servo_id == 254


@pytest.mark.parametrize(('params', 'ok'), [
    (b'\xf4\x01', True), (b'\x0c\xfe', True),      # 500, -500
    (b'\x55\x55', False), (b'\x33\x55', False),     # 21845, 21811: phantom values
    (b'\x0b\xfe', False),                         # -501
])
def test_pos_read_values_outside_what_a_servo_reports_are_implausible(params, ok):
    frame = Frame(1, C.POS_READ, params)
    if ok:
        assert check_plausible(frame) == frame.values()
    else:
        with pytest.raises(ImplausibleReplyError, match='POS_READ reply .* is impossible'):
            check_plausible(frame)


def test_pack_refuses_values_out_of_the_field_range():
    with pytest.raises(ProtocolError, match='MOVE_TIME_WRITE request takes HH'):
        pack_params(C.MOVE_TIME_WRITE, (70000, 0))
    with pytest.raises(ProtocolError, match='MOVE_START request takes no fields'):
        pack_params(C.MOVE_START, (1,))
    with pytest.raises(FrameError, match='servo ID 255'):
        encode_frame(255, C.POS_READ)


def test_unit_conversions_use_a_quarter_degree_step():
    assert units_to_degrees(1000) == pytest.approx(240.0)
    assert degrees_to_units(119.52) == 498
    assert units_to_radians(375) == pytest.approx(math.pi / 2)
    assert radians_to_units(math.pi / 2) == 375
    assert offset_to_degrees(-125) == pytest.approx(-30.0)
    assert millivolts_to_volts(7400) == pytest.approx(7.4)
    assert seconds_to_ms(0.25) == 250
    assert wire_time(6) == pytest.approx(0.52e-3, abs=0.01e-3)
    assert wire_time(10) == pytest.approx(0.87e-3, abs=0.01e-3)
    with pytest.raises(ProtocolError, match='cannot convert nan'):
        radians_to_units(math.nan)
