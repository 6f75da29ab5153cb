from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from worm_driver.errors import ChecksumError, FrameError, ProtocolError, TruncatedFrameError
from worm_driver.protocol import (
    BROADCAST_ID,
    Command,
    decode_frame,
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
    return out + reader.drain(final=True)[0]


def _split(data: bytes, cuts: list[int]) -> list[bytes]:
    points = sorted({c % (len(data) + 1) for c in cuts} | {0, len(data)})
    return [data[a:b] for a, b in zip(points, points[1:], strict=False)]


def _decoded(kind: FrameKind, pieces: list[bytes]) -> list[Frame]:
    """Frames of a stream fed in ``pieces``, drained after each and finally at its end."""
    reader = FrameReader(kind)
    out: list[Frame] = []
    for piece in pieces:
        reader.feed(piece)
        out += reader.drain()[0]
    return out + reader.drain(final=True)[0]


@st.composite
def streams(draw: st.DrawFn) -> bytes:
    """Valid replies, truncated and bit-flipped ones, echoed requests and garbage, mixed."""
    parts: list[bytes] = []
    for _ in range(draw(st.integers(1, 10))):
        kind = draw(st.sampled_from(['reply', 'truncated', 'reply', 'truncated', 'corrupt',
                                     'echo', 'garbage']))
        wire = draw(replies()).encode()
        if kind == 'truncated':  # mostly cut after the command byte, where phantoms start
            cut = st.sampled_from([1, 5, len(wire) - 1]) | st.integers(1, len(wire) - 1)
            wire = wire[:draw(cut)]
        elif kind == 'corrupt':
            at = draw(st.integers(0, len(wire) - 1))
            wire = wire[:at] + bytes((wire[at] ^ 1 << draw(st.integers(0, 7)),)) + wire[at + 1:]
        elif kind == 'echo':
            wire = draw(requests()).encode()
        elif kind == 'garbage':
            wire = draw(st.binary(max_size=6).map(lambda b: b.replace(b'\xaa', b'\x55')))
        parts.append(wire)
    return b''.join(parts)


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


@settings(max_examples=3000, deadline=None)
@given(streams(), st.lists(st.integers(0, 200), max_size=12),
       st.sampled_from([FrameKind.REPLY, FrameKind.ANY]))
def test_the_frames_read_are_the_same_for_every_chunking_of_the_stream(data, cuts, kind):
    # byte by byte is the chunking that completes a phantom before the frame inside it arrives
    whole = _decoded(kind, [data])
    assert _decoded(kind, [data[i:i + 1] for i in range(len(data))]) == whole
    assert _decoded(kind, _split(data, cuts)) == whole


@pytest.mark.parametrize('servo_id, cut', [
    (26, '55 55 1a 05 1c'),      # the phantom 55 55 1a 05 1c 55 55 1a: POS_READ 21845
    (1, '55 55 01 05 1c 33'),    # a 6-byte cut whose low byte is 0x33: phantom 21811
])
def test_a_cut_frame_and_the_next_one_in_two_chunks_give_the_real_frame(servo_id, cut):
    real = encode_frame(servo_id, Command.POS_READ, b'\xf4\x01')
    wire = bytes.fromhex(cut) + real
    assert decode_frame(wire[:8]).params[1] == 0x55  # the first 8 bytes check out as a frame
    reader = FrameReader()
    reader.feed(wire[:8])
    assert reader.drain()[0] == [] and reader.holding
    reader.feed(wire[8:])
    assert reader.drain()[0] == [Frame(servo_id, Command.POS_READ, b'\xf4\x01')]


def test_a_held_frame_is_accepted_when_the_stream_ends():
    # a valid reply whose checksum byte is 0x55 could start a header: held, then accepted
    wire = encode_frame(137, Command.POS_READ, bytes((0x00, 0x00)))
    assert wire[-1] == 0x55
    reader = FrameReader()
    reader.feed(wire)
    assert reader.next_frame() is None and reader.holding
    assert reader.next_frame(final=True) == Frame(137, Command.POS_READ, b'\x00\x00')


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
