"""Scans that miss nothing: bad or lost replies asked again, duplicates only from valid replies."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from worm_driver.protocol import Command, encode_frame
from worm_driver.scan import retry_timeout, scan
from worm_driver.transport import Bus, BusSettings, EchoMode


OUTCOMES = ('ok', 'drop', 'corrupt', 'partial')


class ScanPort:
    """
    Answers each ID_READ to an ID by the next of its scripted outcomes (then 'ok' if present).

    'ok' is a valid reply (two of them back to back for an ID in ``twins``), 'drop' nothing,
    'corrupt' a reply with one bit flipped, 'partial' its first 4 bytes. Time is a fake clock:
    a read that finds nothing waits out its timeout.
    """

    def __init__(self, present: set[int], script: dict[int, list[str]],
                 twins: frozenset[int] = frozenset()) -> None:
        self.timeout: float | None = 0.012
        self.now = 0.0
        self.present, self.twins = present, twins
        self.script = {k: list(v) for k, v in script.items()}
        self.asked: dict[int, int] = {}
        self._out = b''

    def clock(self) -> float:
        return self.now

    def write(self, data: bytes) -> int:
        sid = data[2]
        if data[4] != Command.ID_READ:
            return len(data)
        self.asked[sid] = self.asked.get(sid, 0) + 1
        self.now += 0.0006  # the request and the reply on the wire
        if sid not in self.present:
            return len(data)
        todo = self.script.get(sid, [])
        outcome = todo.pop(0) if todo else 'ok'
        reply = encode_frame(sid, Command.ID_READ, bytes([sid]))
        if outcome == 'ok':
            self._out = reply * (2 if sid in self.twins else 1)
        elif outcome == 'corrupt':
            self._out = reply[:5] + bytes([reply[5] ^ 0x10]) + reply[6:]
        elif outcome == 'partial':
            self._out = reply[:4]
        return len(data)

    def read(self, size: int = 1) -> bytes:
        if not self._out:
            self.now += self.timeout or 0.0
            return b''
        out, self._out = self._out[:size], self._out[size:]
        self.now += 0.0001
        return out

    def reset_input_buffer(self) -> None:
        self._out = b''


def _bus(port: ScanPort) -> Bus:
    return Bus(port, BusSettings(0.012, 0, EchoMode.AUTO), clock=port.clock)


def test_one_corrupt_reply_is_asked_again_not_called_a_duplicate():
    port = ScanPort({1, 2, 3, 4, 5}, {4: ['corrupt']})
    result = scan(_bus(port), range(0, 8))
    assert result.present == (1, 2, 3, 4, 5) and result.flagged == ()
    assert result.recovered == (4,) and 4 in result.retried


def test_one_dropped_reply_is_asked_again_and_found():
    port = ScanPort({1, 2, 3, 4, 5}, {3: ['drop']})
    result = scan(_bus(port), range(0, 8))
    assert result.present == (1, 2, 3, 4, 5) and result.recovered == (3,)


def test_only_two_valid_replies_to_one_request_make_a_duplicate():
    port = ScanPort({1, 2, 3}, {3: ['corrupt'] * 5}, twins=frozenset({2}))
    result = scan(_bus(port), range(0, 5))
    assert result.duplicates == (2,) and result.garbled == (3,) and result.present == (1, 2)


def test_silent_ids_are_asked_again_with_the_measured_reply_time_only():
    port = ScanPort({1}, {})
    start = port.now
    result = scan(_bus(port), range(0, 100), retries=2)
    assert result.present == (1,) and port.asked[50] == 3 and port.asked[1] == 2  # + dup check
    # 99 silent IDs: 12 ms once, then twice the 4 ms floor (the reply took < 1 ms)
    assert port.now - start < 99 * (0.012 + 2 * 0.0046) + 0.05
    assert retry_timeout(0.012, []) == 0.012 and retry_timeout(0.03, [0.016]) == 0.03


@settings(max_examples=300, deadline=None)
@given(present=st.sets(st.integers(0, 20), max_size=8),
       twins=st.sets(st.integers(0, 20), max_size=3),
       scripts=st.dictionaries(st.integers(0, 20), st.lists(st.sampled_from(OUTCOMES),
                                                             max_size=5)),
       retries=st.integers(0, 3))
def test_a_scan_never_invents_a_duplicate_nor_misses_a_reachable_servo(present, twins, scripts,
                                                                      retries):
    twins = frozenset(twins & present)
    port = ScanPort(present, scripts, twins)
    result = scan(_bus(port), range(0, 21), retries=retries)
    for sid in range(0, 21):
        asks = scripts.get(sid, [])[:retries + 1]
        asks += ['ok'] * (retries + 1 - len(asks))
        reachable = sid in present and 'ok' in asks
        assert (sid in result.present) == reachable, (sid, asks)
        if sid in result.duplicates:
            assert sid in twins
        if sid in result.garbled:
            assert sid in present and not reachable and set(asks) != {'drop'}
        assert port.asked.get(sid, 0) <= retries + 2  # the asks and one duplicate check
    first = {sid: (scripts.get(sid) or ['ok'])[0] for sid in result.present}
    assert set(result.recovered) == {sid for sid, outcome in first.items() if outcome != 'ok'}
