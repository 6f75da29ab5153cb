"""
The twin's loop health over a run, read from the ``/diagnostics`` it published into the bag.

The twin node publishes one ``DiagnosticStatus`` named ``<node>: simulation`` per diagnostics
window, with its real-time factor over the window and the time it dropped in total
(worm_sim.health.loop_health). A comparison made while the twin fell behind real time is not
a comparison with the robot's twin: :func:`twin_loop` gathers those windows and
:attr:`TwinLoop.valid` says whether the run kept time.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from worm_bag.reader import BagData
from worm_sim.twin_loop import MIN_REAL_TIME_FACTOR  # the twin's own rule for being behind


__all__ = ['DIAGNOSTICS', 'DIAGNOSTIC_ARRAY', 'MIN_REAL_TIME_FACTOR', 'TwinLoop',
           'shared_domain', 'simulation_windows', 'twin_loop']

DIAGNOSTICS = '/diagnostics'
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'
_SUFFIX = ': simulation'


@dataclass(frozen=True)
class TwinLoop:
    """The twin's diagnostics windows of one run (real-time runs only)."""

    windows: int
    real_time: bool
    real_time_factor_min: float
    real_time_factor_mean: float
    dropped_s: float
    tick_mean_ms: float
    cpu_percent_mean: float

    @property
    def valid(self) -> bool:
        """True if the twin kept real time throughout (or ran as fast as possible on /clock)."""
        if not self.real_time:
            return True
        return self.dropped_s == 0.0 and self.real_time_factor_min >= MIN_REAL_TIME_FACTOR

    def problem(self) -> str:
        """'' if valid, else what went wrong, in words."""
        if self.valid:
            return ''
        return (f'the twin fell behind real time: real-time factor {self.real_time_factor_min:.2f}'
                f' at worst (mean {self.real_time_factor_mean:.2f}), {self.dropped_s:.3f} s '
                'dropped')


def _number(values: dict[str, str], key: str) -> float:
    try:
        return float(values[key])
    except (KeyError, ValueError):
        return math.nan


def simulation_windows(messages: list[tuple[int, Any]]) -> list[dict[str, str]]:
    """The key/values of the twin's simulation statuses in DiagnosticArray messages, in order."""
    found = []
    for _, msg in messages:
        for status in msg.status:
            if status.name.endswith(_SUFFIX):
                found.append({kv.key: kv.value for kv in status.values})
    return found


def shared_domain(bag: BagData, topic: str = DIAGNOSTICS) -> str:
    """'' or the first WARN of a node's ``sole publisher`` check (worm_common.diagnostics)."""
    if not bag.has(topic, DIAGNOSTIC_ARRAY):
        return ''
    for _, msg in bag.messages[topic]:
        for status in msg.status:
            level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
            if status.name.endswith(': sole publisher') and level >= 1:
                return f'{status.name.split(":")[0]}: {status.message}'
    return ''


def twin_loop(bag: BagData, topic: str = DIAGNOSTICS) -> TwinLoop | None:
    """The twin's loop health from ``topic`` in ``bag``; None if the bag holds no twin windows."""
    if not bag.has(topic, DIAGNOSTIC_ARRAY):
        return None
    found = simulation_windows(bag.messages[topic])
    if not found:
        return None
    steady = found
    rtf = [_number(w, 'real_time_factor') for w in steady]
    rtf = [r for r in rtf if math.isfinite(r)]
    ticks = [_number(w, 'tick_mean_ms') for w in steady]
    cpu = [_number(w, 'cpu_percent') for w in steady]
    dropped = max((_number(w, 'dropped_s') for w in found), default=0.0)
    return TwinLoop(
        windows=len(steady),
        real_time=found[-1].get('real_time', 'true') == 'true',
        real_time_factor_min=min(rtf, default=math.nan),
        real_time_factor_mean=sum(rtf) / len(rtf) if rtf else math.nan,
        dropped_s=dropped if math.isfinite(dropped) else 0.0,
        tick_mean_ms=_mean(ticks), cpu_percent_mean=_mean(cpu))


def _mean(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return sum(finite) / len(finite) if finite else math.nan
