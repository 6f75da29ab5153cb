"""The bus under bad replies, on a scripted port and a fake clock: what it waits for."""

from __future__ import annotations

import pytest

from worm_driver.errors import CorruptReplyError, ServoNotFoundError
from worm_driver.protocol import Command, encode_frame
from worm_driver.transport import Bus, BusSettings, EchoMode, ReplyTimer


def _pos(servo_id: int, value: int) -> bytes:
    return encode_frame(servo_id, Command.POS_READ, value.to_bytes(2, 'little', signed=True))


class ScriptedPort:
    """
    Answers each write with the next scripted reply, handed out in the scripted chunks.

    A read that finds nothing waits out its timeout on the fake clock (``waited`` counts them),
    as a real port does.
    """

    def __init__(self, replies: list[list[bytes]], echo: bool = False,
                 step: float = 0.0001) -> None:
        self.timeout: float | None = 0.05
        self.step = step
        self.now = 0.0
        self.waited = 0
        self.echo = echo
        self._replies = list(replies)
        self._chunks: list[bytes] = []

    def clock(self) -> float:
        return self.now

    def write(self, data: bytes) -> int:
        if data[4] in (Command.POS_READ, Command.TEMP_READ):  # a read: queue its scripted reply
            self._chunks = ([data] if self.echo else []) + (self._replies.pop(0)
                                                            if self._replies else [])
        return len(data)

    def read(self, size: int = 1) -> bytes:
        if not self._chunks:
            self.waited += 1
            self.now += self.timeout or 0.0
            return b''
        chunk = self._chunks[0]
        out, rest = chunk[:size], chunk[size:]
        self._chunks[0:1] = [rest] if rest else []
        self.now += self.step
        return out

    def reset_input_buffer(self) -> None:
        self._chunks = []


@pytest.mark.parametrize('echo', [EchoMode.OFF, EchoMode.AUTO])
def test_a_phantom_frame_in_the_read_chunking_never_replaces_the_real_reply(echo):
    # the issue's bytes: a cut frame, then servo 26's real reply (500); Bus.read reads 8 first
    wire = bytes.fromhex('55 55 1a 05 1c') + _pos(26, 500)
    port = ScriptedPort([[wire[:8], wire[8:]]])
    bus = Bus(port, BusSettings(timeout=0.05, retries=0, echo=echo), clock=port.clock)
    assert bus.read(26, Command.POS_READ) == (500,)


def test_a_complete_reply_with_a_bad_checksum_is_retried_at_once():
    bad = bytearray(_pos(1, 500))
    bad[-1] ^= 0x10
    port = ScriptedPort([[bytes(bad)], [_pos(1, 500)]])
    bus = Bus(port, BusSettings(timeout=0.05, retries=1), clock=port.clock)
    assert bus.read(1, Command.POS_READ) == (500,)
    assert port.waited == 0 and port.now < 0.001  # no timeout was waited out
    assert bus.counters.checksum_errors == 1 and bus.counters.retries == 1


@pytest.mark.parametrize('flip', [2, 3, 4, 5, 6])
def test_a_bit_flip_anywhere_past_the_header_fails_the_attempt_without_waiting(flip):
    bad = bytearray(_pos(1, 500))
    bad[flip] ^= 0x04
    port = ScriptedPort([[bytes(bad)]])
    bus = Bus(port, BusSettings(timeout=0.05, retries=0), clock=port.clock)
    with pytest.raises(CorruptReplyError, match='no valid reply'):
        bus.read(1, Command.POS_READ)
    assert port.waited == 0


def test_an_implausible_position_is_refused_counted_and_retried():
    port = ScriptedPort([[_pos(1, 5000)], [_pos(1, 498)]])
    bus = Bus(port, BusSettings(timeout=0.05, retries=1), clock=port.clock)
    assert bus.read(1, Command.POS_READ) == (498,)
    assert bus.counters.implausible == 1 and port.waited == 0
    failures = bus.last_failures
    assert len(failures) == 1 and '1 implausible' in str(failures[0])


def test_a_lost_reply_waits_the_measured_reply_time_not_the_full_timeout():
    port = ScriptedPort([[_pos(1, 498)]] * 20 + [[]])
    bus = Bus(port, BusSettings(timeout=0.05, retries=0, min_timeout=0.005), clock=port.clock)
    assert bus.reply_timeout == 0.05  # nothing timed yet
    for _ in range(20):
        bus.read(1, Command.POS_READ)
    assert bus.reply_timeout == pytest.approx(0.005)
    with pytest.raises(ServoNotFoundError, match='of 5 ms'):
        bus.read(1, Command.POS_READ)
    with pytest.raises(ServoNotFoundError, match='in 3 attempt.* of 5, 10, 20 ms'):
        bus.read(1, Command.POS_READ, retries=2)


def test_reply_timer_follows_slow_replies_within_the_settings():
    settings = BusSettings(timeout=0.05, min_timeout=0.005)
    timer = ReplyTimer()
    assert timer.timeout(settings) == 0.05
    for _ in range(30):
        timer.record(0.01)  # a slow USB adapter
    assert timer.timeout(settings) == pytest.approx(0.02, rel=0.05)  # twice the reply time
    first = timer.timeout(settings)
    assert timer.timeout(settings, attempt=1) == pytest.approx(2 * first)  # a retry waits longer
    assert timer.timeout(settings, attempt=3) == 0.05
    timer.record(0.2)
    assert timer.timeout(settings) == 0.05
    timer.record(0.001)
    assert timer.timeout(BusSettings(timeout=0.05)) == 0.05  # no min_timeout: no adapting


def test_a_late_reply_lengthens_the_timeout_and_a_lost_one_does_not():
    port = ScriptedPort([[_pos(1, 498)]] * 20 + [[], [_pos(1, 498)], [_pos(1, 498), _pos(2, 415)],
                                                 [], [_pos(3, 548)]], step=0.002)
    bus = Bus(port, BusSettings(timeout=0.05, retries=1, min_timeout=0.002), clock=port.clock)
    for _ in range(20):
        bus.read(1, Command.POS_READ)
    short = bus.reply_timeout
    assert bus.read(1, Command.POS_READ) == (498,)  # first attempt lost, the retry answered
    assert bus.reply_timeout == short  # lost or late: not known yet
    assert bus.read(2, Command.POS_READ) == (415,)  # servo 1's second reply comes first: late
    longer = bus.reply_timeout
    assert longer == pytest.approx(2 * short, rel=0.15)
    assert bus.read(3, Command.POS_READ) == (548,)  # a lost reply with no late copy after it
    assert bus.reply_timeout == pytest.approx(longer, rel=0.05)
