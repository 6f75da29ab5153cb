"""
Bus cycle rate on the virtual LX-16A bus with wire timing, against the wire-time limit.

A cycle is 5 POS_READ (6-byte request, 8-byte reply) and 5 moves: either 5 MOVE_TIME_WRITE
(10 bytes each) or, as the bus node sends them, 5 MOVE_TIME_WAIT_WRITE and a broadcast MOVE_START
(6 bytes), one port write per frame or (as the node does) all in one write. The limit is
those bytes at 10 bits each at 115200 baud; the goal is >= 90 % of it. Then where a POS_READ
round trip goes (timestamps around every port call here and in a traced emulator process), the
round-trip floor of a bare pty on this machine, and the recovery time after a replug.

    .venv/bin/python bench/bus_rate.py [--cycles 300] [--latency 0.0001] [--poll 0.001]
        [--breakdown 300] [--recovery 10]

The emulator runs as ``worm bus emulate --wire-timing --poll 0.001`` in its own process: it polls
for the next request for 1 ms after each reply, so it sees a request when it arrives rather than
when a sleeping process wakes (``--poll 0`` measures the sleeping emulator).
"""

from __future__ import annotations

import argparse
from bisect import bisect_left, bisect_right
from collections.abc import Iterator
import contextlib
import json
import os
from pathlib import Path
import select
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import tty

import serial

from worm_driver.protocol import BROADCAST_ID, Command, wire_time
from worm_driver.servo import move_start_all, Servo
from worm_driver.transport import Bus, BusSettings, EchoMode
from worm_driver.virtual import VirtualBus


IDS = (1, 2, 3, 4, 5)


def cycle_bytes(preset: bool) -> int:
    """Bytes on the wire in one cycle."""
    reads = len(IDS) * (6 + 8)
    moves = len(IDS) * 10 + (6 if preset else 0)
    return reads + moves


def run(bus: Bus, cycles: int, mode: str) -> tuple[float, float]:
    """Cycles per second over ``cycles`` cycles, and this process's CPU time per cycle [s]."""
    servos = [Servo(bus, i) for i in IDS]
    cpu = time.process_time()
    start = time.perf_counter()
    for n in range(cycles):
        target = 400 + (n % 200)
        for s in servos:
            s.position()
        if mode == 'batch':
            bus.write_many([(i, Command.MOVE_TIME_WAIT_WRITE, (target, 20)) for i in IDS]
                           + [(BROADCAST_ID, Command.MOVE_START, ())])
            continue
        for s in servos:
            (s.preset_move if mode == 'preset' else s.move)(target, 20)
        if mode == 'preset':
            move_start_all(bus)
    elapsed = time.perf_counter() - start
    return cycles / elapsed, (time.process_time() - cpu) / cycles


def recovery(link: Path, trials: int) -> list[float]:
    """Seconds from replug to the bus node core's first complete joint state (50 Hz updates)."""
    import logging

    from worm_driver.config import BusConfig
    from worm_driver.driver import BusDriver

    logging.disable(logging.CRITICAL)
    times: list[float] = []
    with VirtualBus(link, IDS) as vbus:
        driver = BusDriver(BusConfig(port=str(link)))

        def complete_sample() -> None:
            while True:
                update = driver.update()
                if update.joint_state and len(update.joint_state.names) == len(IDS):
                    return
                time.sleep(0.02)
        for trial in range(trials):
            complete_sample()
            vbus.unplug()
            away = time.monotonic() + 0.5 + 0.1 * trial
            while time.monotonic() < away:
                driver.update()
                time.sleep(0.02)
            vbus.replug()
            t0 = time.monotonic()
            complete_sample()
            times.append(time.monotonic() - t0)
        driver.shutdown()
    return times


class TimedPort:
    """A pyserial port that logs (call, start, end, bytes) around each write and read."""

    def __init__(self, port: serial.Serial, log: list[tuple[str, float, float, int]]) -> None:
        self._port, self._log = port, log
        self.timeout = port.timeout  # the bus sets it before each read; passed on there
        self.reset_input_buffer = port.reset_input_buffer

    def write(self, data: bytes) -> int | None:
        """Write and log."""
        t = time.monotonic()
        n = self._port.write(data)
        self._log.append(('write', t, time.monotonic(), len(data)))
        return n

    def read(self, size: int = 1) -> bytes:
        """Read (with this port's timeout) and log."""
        t = time.monotonic()
        if self._port.timeout != self.timeout:
            self._port.timeout = self.timeout
        data = self._port.read(size)
        self._log.append(('read', t, time.monotonic(), len(data)))
        return data


def serve_traced(link: str, out: str, latency: float, poll: float) -> None:
    """The breakdown's emulator process: wire timing on, its timing log dumped on SIGTERM."""
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with VirtualBus(link, IDS, wire_timing=True, reply_latency=latency, poll=poll) as vbus:
        vbus.timing = []
        print(link, flush=True)
        while not stop.wait(0.2):
            pass
        log = list(vbus.timing)
    Path(out).write_text(json.dumps(log), encoding='utf-8')


def breakdown(tmp: Path, latency: float, poll: float, cycles: int) -> dict[str, list[float]]:
    """Move cycles against a traced emulator; segments of the POS_READ round trips [s]."""
    link, out = tmp / 'traced', tmp / 'timing.json'
    host: list[tuple[str, float, float, int]] = []
    with _emulator(link, latency, poll, traced=out), \
            serial.Serial(str(link), 115200, timeout=0.05) as port:
        bus = Bus(TimedPort(port, host), BusSettings(timeout=0.05, retries=0, echo=EchoMode.OFF))
        run(bus, 20, 'move')
        host.clear()
        run(bus, cycles, 'move')
    return segments(host, json.loads(out.read_text(encoding='utf-8')))


def segments(host: list[tuple[str, float, float, int]],
             emu: list[tuple[str, float, float]]) -> dict[str, list[float]]:
    """Match the host's calls with the emulator's log (one clock: CLOCK_MONOTONIC)."""
    seen = [e for e in emu if e[0] == 'seen']
    sent = [e[2] for e in emu if e[0] == 'sent']
    seen_at = [e[1] for e in seen]
    out: dict[str, list[float]] = {k: [] for k in (
        'round trip', 'host write() call', 'host write() returns -> emulator sees it',
        'emulator reply late', 'emulator write() -> host read() returns',
        'host: reply -> next request')}
    for p, a, b in zip(host, host[1:], host[2:], strict=False):
        if p[0] == 'read' and a[0] == 'write':
            out['host: reply -> next request'].append(a[1] - p[2])
        # A request right after a reply (not the one after the moves, which waits for them).
        if not (p[0] == 'read' and a[0] == 'write' and a[3] == 6 and b[0] == 'read'):
            continue
        i = bisect_left(seen_at, a[1])
        if i == len(seen) or seen[i][2] != seen[i][1]:
            continue  # the emulator did not see it on an idle wire
        j = bisect_right(sent, b[2]) - 1
        out['round trip'].append(b[2] - a[1])
        out['host write() call'].append(a[2] - a[1])
        out['host write() returns -> emulator sees it'].append(seen[i][1] - a[2])
        out['emulator write() -> host read() returns'].append(b[2] - sent[j])
    out['emulator reply late'] = [e[2] - e[1] for e in emu if e[0] == 'sent']
    return out


def respond(fd: int, hold: float) -> None:
    """The floor's responder: polls the pty master, answers 8 bytes ``hold`` s after a request."""
    os.set_blocking(fd, False)
    while True:
        if not select.select([fd], [], [], 0)[0]:
            os.sched_yield()
            continue
        data, t = os.read(fd, 64), time.monotonic()
        if data == b'q':
            return
        while time.monotonic() < t + hold:
            os.sched_yield()
        os.write(fd, b'\x55' * 8)


def pty_floor(hold: float, n: int = 1000) -> list[float]:
    """Round trips on a bare pty minus ``hold`` [s]: no library, no model, a polling responder."""
    master, slave = os.openpty()
    tty.setraw(slave)
    proc = subprocess.Popen([sys.executable, __file__, '--respond', str(master), str(hold)],
                            pass_fds=(master,))
    os.close(master)
    times = []
    try:
        for _ in range(n + 20):
            t = time.monotonic()
            os.write(slave, b'\x55' * 6)
            got = 0
            while got < 8:
                select.select([slave], [], [], 0.1)
                got += len(os.read(slave, 8 - got))
            times.append(time.monotonic() - t - hold)
    finally:
        os.write(slave, b'q')
        proc.wait(timeout=10)
        os.close(slave)
    return times[20:]


def _us(values: list[float]) -> str:
    ordered = sorted(values)
    return (f'{statistics.median(ordered) * 1e6:6.0f} us (p90 '
            f'{ordered[int(0.9 * (len(ordered) - 1))] * 1e6:.0f})')


def print_breakdown(tmp: Path, latency: float, poll: float, cycles: int) -> None:
    """Where a POS_READ round trip goes, then the bare pty floor."""
    wire = wire_time(6 + 8) + latency
    parts = breakdown(tmp, latency, poll, cycles)
    print(f'POS_READ round trips with an idle wire ({len(parts["round trip"])}, host calls and '
          f'emulator traced), median:')
    print(f'  {"round trip":42} {_us(parts["round trip"])}; wire + latency {wire * 1e6:.0f} us')
    for name, values in parts.items():
        if name != 'round trip':
            print(f'  {name:42} {_us(values)}')
    floor = pty_floor(wire)
    print(f'bare pty floor (no library, responder polling, reply {wire * 1e6:.0f} us after the '
          f'request): round trip - {wire * 1e6:.0f} us = {_us(floor)}')
    move = wire_time(cycle_bytes(False))
    ceiling = move / (move + len(IDS) * (latency + statistics.median(floor)))
    print(f'  so with zero library time a move cycle (5 round trips) reaches at most '
          f'{ceiling:.1%} of the wire limit here')


@contextlib.contextmanager
def _emulator(link: Path, latency: float, poll: float,
              traced: Path | None = None) -> Iterator[int]:
    """The virtual bus with wire timing as ``worm bus emulate`` (or traced) in its own process."""
    cmd = [sys.executable, '-c', 'import sys; from worm_cli.cli import main; sys.exit(main())',
           'bus', 'emulate', '--link', str(link), '--wire-timing', '--latency', str(latency),
           '--poll', str(poll)]
    if traced is not None:  # the traced one writes its log when terminated: wait for it
        cmd = [sys.executable, __file__, '--serve-traced', str(link), str(traced),
               '--latency', str(latency), '--poll', str(poll)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout is not None
        proc.stdout.readline()
        yield proc.pid
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def print_rates(link: Path, args: argparse.Namespace) -> None:
    """The cycle-rate table against the wire limit."""
    with _emulator(link, args.latency, args.poll) as pid, \
            serial.Serial(str(link), 115200, timeout=0.05) as port:
        bus = Bus(port, BusSettings(timeout=0.05, retries=0, echo=EchoMode.OFF))
        run(bus, 20, 'move')  # warm up
        print(f'virtual bus, wire timing on, reply latency {args.latency * 1e3:.2f} ms, poll '
              f'{args.poll * 1e3:g} ms, {args.cycles} cycles')
        print(f'{"cycle":34} {"bytes":>5} {"limit/s":>8} {"+lat/s":>7} {"got/s":>7} '
              f'{"of limit":>8} {"host CPU/cycle":>14}')
        for mode, name in (('move', '5 POS_READ + 5 MOVE_TIME_WRITE'),
                           ('preset', '5 POS_READ + 5 preset + MOVE_START'),
                           ('batch', '  the same, moves in one write')):
            n = cycle_bytes(mode != 'move')
            limit = 1.0 / wire_time(n)
            with_latency = 1.0 / (wire_time(n) + len(IDS) * args.latency)
            got, cpu = run(bus, args.cycles, mode)
            print(f'{name:34} {n:>5} {limit:>8.1f} {with_latency:>7.1f} {got:>7.1f} '
                  f'{got / limit:>8.1%} {cpu * 1e3:>11.2f} ms')
        print(f'bus errors: timeouts {bus.counters.timeouts}, '
              f'checksum {bus.counters.checksum_errors}; emulator in its own process (pid {pid})')


def _load() -> str:
    return 'load average ' + ' '.join(f'{x:.2f}' for x in os.getloadavg())


def main() -> None:
    """Run the bench (or, with a hidden option, one of its helper processes)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--cycles', type=int, default=300)
    parser.add_argument('--latency', type=float, default=0.0001, help='virtual reply latency [s]')
    parser.add_argument('--poll', type=float, default=0.001,
                        help='emulator polls for the next request this long after a reply [s]')
    parser.add_argument('--breakdown', type=int, default=300, metavar='N',
                        help='trace N move cycles to show where a round trip goes (0: skip)')
    parser.add_argument('--recovery', type=int, default=10, metavar='N',
                        help='also time N unplug/replug recoveries of the bus node core')
    parser.add_argument('--serve-traced', nargs=2, help=argparse.SUPPRESS)
    parser.add_argument('--respond', nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve_traced:
        return serve_traced(*args.serve_traced, args.latency, args.poll)
    if args.respond:
        return respond(int(args.respond[0]), float(args.respond[1]))
    print(f'{_load()} ({os.cpu_count()} CPUs)')
    with tempfile.TemporaryDirectory() as tmp:
        print_rates(Path(tmp) / 'bus', args)
        if args.breakdown:
            print_breakdown(Path(tmp), args.latency, args.poll, args.breakdown)
        if args.recovery:
            times = recovery(Path(tmp) / 'bus2', args.recovery)
            print(f'replug -> first complete joint state ({args.recovery} trials, port away '
                  f'0.5..{0.5 + 0.1 * (args.recovery - 1):.1f} s): median '
                  f'{statistics.median(times):.3f} s, max {max(times):.3f} s')
    print(_load())


if __name__ == '__main__':
    main()
