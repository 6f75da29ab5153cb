#!/usr/bin/env python3
"""
Signal soak: SIGINT or SIGTERM at random moments (0–3 s) to every executable and waiting verb.

The rules of tests/signal_fuzz.py (exit within 2 s with 0 or by the signal, no traceback,
readable bags, the bus node's on_shutdown, nothing left running), ``--count`` trials per
target from ``--seed``, then a table per target: trials, failures, exit codes, exit time.

    .venv/bin/python bench/signal_soak.py --count 20 [--seed 1] [--targets bus,demo]
"""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict
import os
from pathlib import Path
import statistics
import sys
import tempfile


sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.signal_fuzz import run_trial, schedule, TARGETS, TrialResult


def _row(name: str, results: list[TrialResult]) -> str:
    failed = [r for r in results if r.problems]
    codes = Counter(r.code for r in results)
    times = [r.exit_time for r in results if r.exit_time is not None]
    notes = sum(bool(r.notes) for r in results)
    return (f'| {name} | {len(results)} | {len(failed)} | '
            f'{", ".join(f"{c}×{n}" for c, n in sorted(codes.items(), key=str))} | '
            f'{statistics.median(times):.2f} | {max(times):.2f} | {notes} |')


def main(argv: list[str] | None = None) -> int:
    """Run the soak; 1 if any trial broke a rule."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--count', type=int, default=10, help='trials per target')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--targets', help=f'comma-separated subset of: {", ".join(TARGETS)}')
    p.add_argument('--domain', type=int, default=60, help='first ROS_DOMAIN_ID to use')
    args = p.parse_args(argv)
    targets = args.targets.split(',') if args.targets else None
    trials = schedule(args.seed, args.count, targets)
    base = Path(tempfile.mkdtemp(prefix='signal-soak-'))
    by_target: dict[str, list[TrialResult]] = defaultdict(list)
    for i, trial in enumerate(trials):
        result = run_trial(trial, args.domain + i % 40, base / f'{i:04d}')
        by_target[trial.target].append(result)
        status = 'ok' if not result.problems else 'FAILED: ' + '; '.join(result.problems)
        print(f'{i + 1}/{len(trials)} {trial}: exit {result.code} {status}'
              f'{" (" + result.notes[0] + ")" if result.notes else ""}', flush=True)
        if result.problems:
            print(result.output[-2000:], flush=True)
    print(f'\nseed {args.seed}, {args.count} per target, load average '
          f'{os.getloadavg()[0]:.2f}\n')
    print('| target | trials | failed | exit codes | exit p50 [s] | exit max [s] | '
          'in Python start-up |')
    print('|---|---|---|---|---|---|---|')
    for name, results in by_target.items():
        print(_row(name, results))
    return int(any(r.problems for rs in by_target.values() for r in rs))


if __name__ == '__main__':
    sys.exit(main())
