"""
Bus cycle rate on the virtual LX-16A bus with wire timing, against the wire-time limit.

A cycle is 5 POS_READ (6-byte request, 8-byte reply) and 5 moves: either 5 MOVE_TIME_WRITE
(10 bytes each) or, as the bus node sends them, 5 MOVE_TIME_WAIT_WRITE and a broadcast MOVE_START
(6 bytes), one port write per frame or (as the node does) all in one write. The limit is
those bytes at 10 bits each at 115200 baud; the goal is >= 90 % of it.

    .venv/bin/python bench/bus_rate.py [--cycles 300] [--latency 0.0001] [--recovery 10]
        [--in-process]
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
import contextlib
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
import time

import serial

from worm_driver.bus import Bus, BusSettings, EchoMode
from worm_driver.protocol import BROADCAST_ID, Command, wire_time
from worm_driver.servo import move_start_all, Servo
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

    from worm_driver.config import DriverConfig
    from worm_driver.driver import BusDriver

    logging.disable(logging.CRITICAL)
    times: list[float] = []
    with VirtualBus(link, IDS) as vbus:
        driver = BusDriver(DriverConfig(port=str(link)))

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


@contextlib.contextmanager
def _emulator(link: Path, latency: float, in_process: bool) -> Iterator[str]:
    """The virtual bus with wire timing, in a thread or as ``worm bus emulate``."""
    if in_process:
        with VirtualBus(link, IDS, wire_timing=True, reply_latency=latency):
            yield ''
        return
    cmd = [sys.executable, '-c', 'import sys; from worm_common.cli import main; sys.exit(main())',
           'bus', 'emulate', '--link', str(link), '--wire-timing', '--latency', str(latency)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout is not None
        proc.stdout.readline()
        yield f'(pid {proc.pid})'
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--cycles', type=int, default=300)
    parser.add_argument('--latency', type=float, default=0.0001, help='virtual reply latency [s]')
    parser.add_argument('--recovery', type=int, default=10, metavar='N',
                        help='also time N unplug/replug recoveries of the bus node core')
    parser.add_argument('--in-process', action='store_true',
                        help='serve the virtual bus from a thread here (shares the GIL)')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        link = Path(tmp) / 'bus'
        with _emulator(link, args.latency, args.in_process) as served:
            port = serial.Serial(str(link), 115200, timeout=0.05)
            bus = Bus(port, BusSettings(timeout=0.05, retries=0, echo=EchoMode.OFF))
            run(bus, 20, 'move')  # warm up
            print(f'virtual bus, wire timing on, reply latency {args.latency * 1e3:.2f} ms, '
                  f'{args.cycles} cycles')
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
                  f'checksum {bus.counters.checksum_errors}; '
                  f'emulator {"in this process" if args.in_process else "in its own process"} '
                  f'{served}')
            port.close()
        if args.recovery:
            times = recovery(Path(tmp) / 'bus2', args.recovery)
            print(f'replug -> first complete joint state ({args.recovery} trials, port away '
                  f'0.5..{0.5 + 0.1 * (args.recovery - 1):.1f} s): median '
                  f'{statistics.median(times):.3f} s, max {max(times):.3f} s')


if __name__ == '__main__':
    main()
