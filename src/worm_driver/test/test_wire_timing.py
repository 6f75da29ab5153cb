"""The virtual bus's wire model on an injected clock: absolute deadlines, never early or late."""

from __future__ import annotations

import threading

import pytest
import serial

from worm_driver.protocol import Command, encode_frame, pack_params


BYTE = 10 / 115200
LATENCY = 0.0001
EPS = 1e-9  # float rounding of the emulator's sums


class FrozenClock:
    """A clock that only moves when the test says so (thread-safe)."""

    def __init__(self, start: float = 100.0) -> None:
        self._now = start
        self._lock = threading.Lock()

    def __call__(self) -> float:
        with self._lock:
            return self._now

    def set(self, value: float) -> None:
        with self._lock:
            self._now = value


def _frame(servo_id: int, command: Command, *values: int) -> bytes:
    return encode_frame(servo_id, command, pack_params(command, values))


def _reply_at(port: serial.Serial, clock: FrozenClock, times: list[float]) -> float | None:
    """Set the clock to each time in turn; the first one at which the 8-byte reply came."""
    for t in times:
        clock.set(t)
        if port.read(8):
            return t
    return None


@pytest.mark.parametrize('poll', [0.0, 0.01])
def test_a_read_after_back_to_back_writes_is_answered_at_its_exact_wire_deadline(make_vbus,
                                                                                 wait_for, poll):
    clock = FrozenClock()
    vbus = make_vbus(wire_timing=True, reply_latency=LATENCY, clock=clock, poll=poll)
    with serial.Serial(str(vbus.link), 115200, timeout=0.05) as port:
        moves = b''.join(_frame(i, Command.MOVE_TIME_WRITE, 500, 20) for i in range(1, 6))
        port.write(moves)
        assert wait_for(lambda: vbus.requests == 5)  # taken in: the read comes separately
        port.write(_frame(1, Command.POS_READ))
        assert wait_for(lambda: vbus.requests == 6)  # seen before the clock moves on
        # The clock stood still while the host wrote: the request waits for the five moves
        # (50 bytes), takes its own 6 bytes, the latency, then the 8 reply bytes.
        deadline = 100.0 + (50 + 6 + 8) * BYTE + LATENCY
        at = [100.0, deadline - 0.002, deadline - 0.0001, deadline + EPS]
        assert _reply_at(port, clock, at) == deadline + EPS


@pytest.mark.parametrize('poll', [0.0, 0.01])
def test_each_reply_of_a_sequence_comes_at_its_deadline_and_not_before(make_vbus, wait_for,
                                                                       poll):
    clock = FrozenClock()
    vbus = make_vbus(wire_timing=True, reply_latency=LATENCY, clock=clock, poll=poll)
    with serial.Serial(str(vbus.link), 115200, timeout=0.05) as port:
        start = 100.0
        for n in range(1, 4):
            port.write(_frame(2, Command.POS_READ))
            assert wait_for(lambda n=n: vbus.requests == n)
            deadline = start + (6 + 8) * BYTE + LATENCY
            at = [deadline - 0.0001, deadline + EPS]
            assert _reply_at(port, clock, at) == deadline + EPS
            start = deadline + EPS  # the next request is seen at once: its wire time starts here


@pytest.mark.parametrize('poll', [-0.001, 1.5])
def test_a_poll_window_outside_0_to_1_s_is_refused(tmp_path, poll):
    from worm_driver.errors import EmulatorError
    from worm_driver.virtual import VirtualBus
    with pytest.raises(EmulatorError, match=f'poll {poll} s is outside 0..1 s'):
        VirtualBus(tmp_path / 'bus', poll=poll)


@pytest.mark.parametrize(('poll', 'expected'), [(0.0, 0.004), (0.01, 0.004 - 0.0005)])
def test_without_poll_the_server_waits_in_the_kernel_until_the_reply_is_due(tmp_path, poll,
                                                                           expected):
    from worm_driver.virtual import VirtualBus
    clock = FrozenClock()
    vbus = VirtualBus(tmp_path / 'bus', clock=clock, poll=poll)
    vbus._pending.append((100.004, 0, b'reply'))      # a reply due in 4 ms
    # The select() timeout: all the way to the deadline by default (no CPU spent polling);
    # with poll, 0.5 ms short of it, then polling.
    assert vbus._select_timeout() == pytest.approx(expected)
    clock.set(100.0039)
    assert vbus._select_timeout() == (pytest.approx(0.0001) if poll == 0.0 else 0.0)
