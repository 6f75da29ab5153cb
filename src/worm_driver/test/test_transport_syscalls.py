"""What one transaction costs the port: calls on the transport per read and per write."""

from __future__ import annotations

from collections import Counter

import pytest

from worm_driver.protocol import Command, encode_frame, pack_params
from worm_driver.transport import Bus, BusSettings, EchoMode


class CountingPort:
    """A transport that answers POS_READ of servo 1 (and echoes when told) and counts calls."""

    def __init__(self, echo: bool) -> None:
        self.timeout: float | None = 0.05
        self.echo = echo
        self.calls: Counter[str] = Counter()
        self._input = b''

    def write(self, data: bytes) -> int:
        self.calls['write'] += 1
        if self.echo:
            self._input += data
        if data[4] == Command.POS_READ:
            params = pack_params(Command.POS_READ, (498,), reply=True)
            self._input += encode_frame(1, Command.POS_READ, params)
        return len(data)

    def read(self, size: int = 1) -> bytes:
        self.calls['read'] += 1
        out, self._input = self._input[:size], self._input[size:]
        return out

    def reset_input_buffer(self) -> None:
        self.calls['flush'] += 1
        self._input = b''


@pytest.mark.parametrize('mode', [EchoMode.OFF, EchoMode.AUTO])
def test_a_read_is_one_flush_one_write_one_read_and_writes_do_not_flush(mode):
    port = CountingPort(echo=False)
    bus = Bus(port, BusSettings(0.05, 0, mode))
    assert bus.read(1, Command.POS_READ) == (498,)
    assert port.calls == {'flush': 1, 'write': 1, 'read': 1}
    port.calls.clear()
    bus.write(1, Command.MOVE_TIME_WRITE, 500, 20)
    bus.write_many([(i, Command.MOVE_TIME_WAIT_WRITE, (500, 20)) for i in (1, 2)])
    assert port.calls == {'write': 2}


def test_in_echo_on_mode_a_write_flushes_before_it_waits_for_its_echo():
    port = CountingPort(echo=True)
    bus = Bus(port, BusSettings(0.05, 0, EchoMode.ON))
    bus.write(1, Command.MOVE_TIME_WRITE, 500, 20)
    assert port.calls['flush'] == 1 and bus.counters.echoes == 1
    assert bus.read(1, Command.POS_READ) == (498,)
    assert port.calls['flush'] == 2 and bus.counters.echoes == 2
