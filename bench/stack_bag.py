"""
Figures of bench/stack_cpu.py read from the demo's bag: topic rates and the twin's loop health.

Rates count each topic's messages by the bag's receive time inside the gait (wall-clock
interval given in seconds since the epoch); the twin's loop health is worm_bag's reading of its
``/diagnostics`` windows over the whole run.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader

from worm_analysis.loop_health import DIAGNOSTICS, simulation_windows, twin_loop
from worm_bag.reader import read_bag
from worm_dds.typestore import typestore


RUNNING = 1   # worm_msgs/GaitStatus.RUNNING


def gait_window(bag: Path) -> tuple[int, int] | None:
    """Receive times [ns] of the first and last gait/status RUNNING in the bag."""
    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == '/worm/gait/status']
        running = [t for c, t, raw in reader.messages(connections=conns)
                   if reader.deserialize(raw, c.msgtype).state == RUNNING]
    return (running[0], running[-1]) if len(running) > 1 else None


def topic_rates(bag: Path, t0: float, t1: float) -> dict[str, float]:
    """Messages per second of every topic while the gait ran (else in [t0, t1], epoch s)."""
    lo, hi = gait_window(bag) or (int(t0 * 1e9), int(t1 * 1e9))
    counts: Counter[str] = Counter()
    with AnyReader([bag], default_typestore=typestore()) as reader:
        for conn, _, _ in reader.messages(start=lo, stop=hi):
            counts[conn.topic] += 1
    return {topic: n / ((hi - lo) * 1e-9) for topic, n in sorted(counts.items())}


def bag_figures(bag: Path, t0: float, t1: float) -> dict[str, Any]:
    """Topic rates during the gait and the twin's loop health and windows over the run."""
    data = read_bag(bag, {DIAGNOSTICS})
    loop = twin_loop(data)
    windows = [{k: float(w[k]) for k in ('real_time_factor', 'dropped_s', 'tick_mean_ms',
                                        'tick_max_ms', 'cpu_percent') if k in w}
               for w in simulation_windows(data.messages.get(DIAGNOSTICS, []))]
    return {'rates_hz': topic_rates(bag, t0, t1),
            'twin_loop': asdict(loop) if loop is not None else None,
            'twin_windows': windows}
