from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from worm_driver.errors import ChecksumError, FrameError, ProtocolError, TruncatedFrameError
from worm_driver.protocol import (
    BROADCAST_ID,
    Command,
    encode_frame,
    Frame,
    is_read,
    reply_length,
    request_length,
)
from worm_driver.reader import FrameKind, FrameReader


READS = [c for c in Command if is_read(c)]


@st.composite
def replies(draw: st.DrawFn) -> Frame:
    command = draw(st.sampled_from(READS))
    size = reply_length(command) - 3
    return Frame(draw(st.integers(0, 253)), command, draw(st.binary(min_size=size, max_size=size)))


@st.composite
def requests(draw: st.DrawFn) -> Frame:
    command = draw(st.sampled_from(list(Command)))
    size = request_length(command) - 3
    servo_id = draw(st.integers(0, BROADCAST_ID))
    return Frame(servo_id, command, draw(st.binary(min_size=size, max_size=size)))


def _all(reader: FrameReader, data: bytes, chunk: int = 0) -> list[Frame]:
    out: list[Frame] = []
    pieces = [data] if not chunk else [data[i:i + chunk] for i in range(0, len(data), chunk)]
    for piece in pieces:
        reader.feed(piece)
        out += reader.drain()[0]
    return out


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200), st.sampled_from(list(FrameKind)))
def test_arbitrary_bytes_raise_only_protocol_errors(data, kind):
    reader = FrameReader(kind)
    reader.feed(data)
    for _ in range(len(data) + 2):
        try:
            if reader.next_frame() is None:
                break
        except ProtocolError:
            continue
    else:
        pytest.fail('reader did not settle')
    assert reader.buffered <= 9


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=40), replies(), st.integers(0, 7))
def test_a_valid_frame_after_garbage_is_never_lost(garbage, frame, chunk):
    got = _all(FrameReader(FrameKind.REPLY), garbage + frame.encode(), chunk)
    assert got and got[-1] == frame


@settings(max_examples=200, deadline=None)
@given(st.binary(min_size=1, max_size=20), replies(), replies())
def test_a_valid_frame_after_a_truncated_one_is_never_lost(garbage, cut, frame):
    wire = cut.encode()
    truncated = wire[:len(wire) - 1 - len(garbage) % (len(wire) - 1)]
    got = _all(FrameReader(FrameKind.REPLY), garbage + truncated + frame.encode())
    assert got and got[-1] == frame


@settings(max_examples=200, deadline=None)
@given(st.lists(requests(), min_size=1, max_size=8), st.integers(1, 11))
def test_back_to_back_frames_round_trip_in_any_chunking(frames, chunk):
    wire = b''.join(f.encode() for f in frames)
    assert _all(FrameReader(FrameKind.REQUEST), wire, chunk) == frames


def test_reader_skips_a_late_byte_and_keeps_the_next_reply():
    reader = FrameReader()
    good = bytes.fromhex('55 55 01 05 1C F4 01 E8')
    reader.feed(b'\x55' + good)
    assert reader.drain()[0] == [Frame(1, Command.POS_READ, b'\xf4\x01')]


def test_reader_reports_a_bad_checksum_and_resyncs():
    reader = FrameReader()
    reader.feed(bytes.fromhex('55 55 01 05 1C F4 01 E9 55 55 01 05 1C F4 01 E8'))
    with pytest.raises(ChecksumError, match='should be 0xe8'):
        reader.next_frame()
    assert reader.next_frame() == Frame(1, Command.POS_READ, b'\xf4\x01')
    assert reader.rejected == 1


def test_reader_rejects_a_length_wrong_for_the_command():
    reader = FrameReader(FrameKind.REPLY)
    reader.feed(bytes.fromhex('55 55 01 03 1C DF'))  # a request, not a reply
    with pytest.raises(FrameError, match='Length 3 is wrong for POS_READ'):
        reader.next_frame()


def test_reader_rejects_broadcast_id_in_replies_and_unknown_commands():
    reader = FrameReader(FrameKind.REPLY)
    reader.feed(encode_frame(BROADCAST_ID, Command.ID_READ, b'\x01'))
    with pytest.raises(FrameError, match='servo ID 254'):
        reader.next_frame()
    reader.reset()
    reader.feed(bytes.fromhex('55 55 01 03 05 F6'))
    with pytest.raises(FrameError, match='command 5 unknown'):
        reader.next_frame()


def test_reader_drops_a_truncated_frame_when_a_complete_one_starts_inside():
    reader = FrameReader(FrameKind.REQUEST)
    reader.feed(bytes.fromhex('55 55 01 07 01 55 55 01 03 1C DF'))  # a move cut after 5 bytes
    frames, errors = reader.drain()
    assert frames == [Frame(1, Command.POS_READ)]
    assert errors and all(isinstance(e, ProtocolError) for e in errors)


def test_reader_prefers_a_valid_frame_inside_a_candidate_that_checks_out():
    # A move to ID 45 whose checksum byte is also the first byte of a complete POS_READ frame.
    wire = bytes.fromhex('55 55 2D 07 01 55 55 01 03 1C DF')
    assert wire[:10] == encode_frame(45, Command.MOVE_TIME_WRITE, wire[5:9])
    reader = FrameReader(FrameKind.REQUEST)
    reader.feed(wire)
    with pytest.raises(TruncatedFrameError, match='overlaps a valid frame 5 bytes in'):
        reader.next_frame()
    assert reader.next_frame() == Frame(1, Command.POS_READ)


def test_reader_waits_for_the_rest_of_a_frame():
    reader = FrameReader()
    wire = bytes.fromhex('55 55 01 05 1C F4 01 E8')
    reader.feed(wire[:5])
    assert reader.next_frame() is None
    reader.feed(wire[5:])
    assert reader.next_frame() == Frame(1, Command.POS_READ, b'\xf4\x01')
