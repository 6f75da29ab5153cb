"""
joint_states rate of the bus-node core under lost and corrupt replies, on the virtual LX-16A bus.

For each fault (``drop=P``: a reply is lost; ``corrupt=P``: one bit of a reply flipped) at
P = 0, 10, 25 and 33 %, the emulator runs as ``worm bus emulate --wire-timing --fault ...`` in its
own process and the core (:class:`~worm_driver.driver.BusDriver`, default parameters: 50 Hz,
telemetry 2 Hz, timeout 50 ms, 2 retries) runs its read cycles on absolute 20 ms deadlines, as
the bus node's worker does, for ``--seconds``. Printed per row: joint_states messages per second
(a message carries the joints that answered) and as a share of the fault-free rate, complete
messages (all five joints) per second, telemetry sweeps per second, cycles in which telemetry
was skipped (positions first), and the attempt timeout the bus measured.

    .venv/bin/python bench/bus_faults.py [--seconds 10] [--rates 0,0.1,0.25,0.33]
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
import contextlib
import logging
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

from worm_driver.config import BusConfig
from worm_driver.driver import BusDriver


WORM = str(Path(sys.executable).with_name('worm'))


@contextlib.contextmanager
def emulator(link: Path, fault: str) -> Iterator[None]:
    """``worm bus emulate --wire-timing`` with ``fault`` in its own process."""
    cmd = [WORM, 'bus', 'emulate', '--link', str(link), '--wire-timing']
    proc = subprocess.Popen(cmd + (['--fault', fault] if fault else []),
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == str(link)
        yield
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def run(link: Path, seconds: float) -> dict[str, float]:
    """The core's read cycles for ``seconds``: rates of messages, complete ones, sweeps."""
    driver = BusDriver(BusConfig(port=str(link)), logger=logging.getLogger('bench'))
    period = 1.0 / driver.config.read_rate
    messages = complete = sweeps = 0
    try:
        driver.update()  # connect, first reads
        start = next_tick = time.monotonic()
        skipped0 = driver._telemetry.skipped
        while (now := time.monotonic()) < start + seconds:
            if now < next_tick:
                time.sleep(next_tick - now)
                continue
            next_tick = max(next_tick + period, time.monotonic() + 0.2 * period)
            update = driver.update()
            sample = update.joint_state
            messages += sample is not None
            complete += sample is not None and len(sample.names) == 5
            sweeps += update.telemetry
        elapsed = time.monotonic() - start
        skipped = driver._telemetry.skipped - skipped0
        timeout = driver.bus.reply_timeout if driver.bus is not None else float('nan')
    finally:
        driver.shutdown()
    return {'rate': messages / elapsed, 'complete': complete / elapsed,
            'sweeps': sweeps / elapsed, 'skipped': skipped / elapsed, 'timeout': timeout}


def main() -> int:
    """Run every fault and rate; print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--rates', default='0,0.1,0.25,0.33')
    args = parser.parse_args()
    rates = [float(r) for r in args.rates.split(',')]
    print(f'load average {" ".join(f"{x:.2f}" for x in os.getloadavg())} '
          f'({os.cpu_count()} CPUs); {args.seconds:g} s per row, read_rate 50 Hz')
    print(f'{"fault":14} {"joint_states/s":>14} {"of 0 %":>7} {"complete/s":>10} '
          f'{"sweeps/s":>8} {"skipped/s":>9} {"timeout":>8}')
    base = None
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ('drop', 'corrupt'):
            for p in rates:
                if p == 0 and base is not None:
                    continue
                fault = f'{kind}={p},seed=1' if p else ''
                link = Path(tmp) / f'bus-{kind}-{p}'
                with emulator(link, fault):
                    row = run(link, args.seconds)
                base = base or row['rate']
                print(f'{fault or "none":14} {row["rate"]:14.1f} {row["rate"] / base:7.0%} '
                      f'{row["complete"]:10.1f} {row["sweeps"]:8.2f} {row["skipped"]:9.1f} '
                      f'{row["timeout"] * 1000:6.1f}ms', flush=True)
    print(f'load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
