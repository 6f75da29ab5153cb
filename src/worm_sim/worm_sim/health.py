"""
The twin's health rules, all of them: the simulation loop, the divergence window, the comparison.

Pure functions of a snapshot returning levels and key/values or
:class:`~worm_description.health.Health` records (the diagnostic_updater pattern), and
:class:`TwinStatus`, what the node notes for them (refused inputs, stamped, and the physics
error). The node publishes the records as ``'<node>: simulation'`` and ``'<node>: divergence'``.

Reading health changes nothing: the loop's statistics are those of the loop's own trailing window
(:meth:`worm_sim.twin_loop.TickLoop.stats`), and the refusals are counted over a window of the
same length ending at the read, from their stamps; two reads in a row give the same answer. No
ROS and no PyBullet import.
"""

from __future__ import annotations

from collections import deque
import math
from typing import TYPE_CHECKING

from worm_description.health import Health, Level
from worm_sim.errors import SimConfigError


if TYPE_CHECKING:
    from worm_sim.config import TwinConfig
    from worm_sim.divergence import DivergenceReport
    from worm_sim.twin_loop import LoopStats, Pace


__all__ = ['DIVERGENCE', 'HARDWARE_ID', 'SIMULATION', 'TwinStatus', 'comparison_health',
           'divergence_health', 'loop_health', 'simulation_health']

#: Status names (the node prefixes its name) and the hardware they are about.
SIMULATION, DIVERGENCE, HARDWARE_ID = 'simulation', 'divergence', 'worm_sim'
#: Refusals closer together than this [s] are counted in one entry (a flood stays small).
_REFUSAL_BUCKET = 0.01


def loop_health(stats: LoopStats, real_time: bool, refused: int = 0, last_refusal: str = '',
                error: str = '') -> tuple[Level, str, dict[str, str]]:
    """Level, message and key/values of the simulation loop over one window."""
    values = {
        'real_time': str(real_time).lower(),
        'real_time_factor': f'{stats.real_time_factor:.3f}',
        'cpu_percent': f'{100 * stats.cpu_fraction:.1f}',
        'sim_time_s': f'{stats.sim_time:.3f}',
        'ticks': str(stats.ticks),
        'overruns': str(stats.overruns_total),
        'overruns_window': str(stats.overruns),
        'dropped_s': f'{stats.dropped_total:.3f}',
        'tick_mean_ms': f'{1e3 * stats.tick_mean:.3f}',
        'tick_max_ms': f'{1e3 * stats.tick_max:.3f}',
        'refused_messages': str(refused),
        'last_refusal': last_refusal,
    }
    rtf = f'real-time factor {stats.real_time_factor:.2f}'
    if error:
        return Level.ERROR, error, values
    if real_time and not stats.keeping_time:
        return (Level.WARN,
                f'falling behind real time: {rtf}, {stats.dropped:.3f} s dropped', values)
    if refused:
        return Level.WARN, f'{refused} input message(s) refused: {last_refusal}', values
    return Level.OK, f'running, {rtf}', values


def divergence_health(rms_all: float, max_all: float, threshold: float,
                      samples: int) -> tuple[Level, str, dict[str, str]]:
    """Level, message and key/values: WARN when the window's RMS error exceeds ``threshold``."""
    values = {'rms_rad': f'{rms_all:.5f}', 'max_rad': f'{max_all:.5f}',
              'threshold_rad': f'{threshold:.5f}', 'samples': str(samples)}
    if samples == 0:
        return Level.STALE, 'no measured joint states yet', values
    if rms_all > threshold:
        return (Level.WARN,
                f'twin diverges: RMS {rms_all:.4f} rad > {threshold:.4f} rad', values)
    return Level.OK, f'twin follows: RMS {rms_all:.4f} rad', values


def simulation_health(config: TwinConfig, stats: LoopStats, refused: int = 0,
                      last_refusal: str = '', error: str = '') -> Health:
    """The loop over one window (:func:`loop_health`) and its setup."""
    level, message, values = loop_health(stats, config.real_time, refused, last_refusal, error)
    setup = {'mode': config.mode.value, 'physics_rate_hz': f'{config.physics_rate:g}',
             'solver_iterations': str(config.solver_iterations)}
    return Health.of(SIMULATION, level, message, {**setup, **values}, HARDWARE_ID)


def comparison_health(report: DivergenceReport, now: float, config: TwinConfig,
                      pace: Pace) -> Health:
    """
    Whether the twin's comparison with the hardware holds at sim time ``now`` [s].

    The window's verdict (:func:`divergence_health`), except: STALE once measured joint_states
    have stopped for longer than the window, and WARN while the twin is behind real time (its
    states are then not those of the moment the hardware was measured).
    """
    level, message, values = divergence_health(report.rms_all, report.max_all,
                                               config.divergence_threshold, report.samples)
    age = now - report.stamp
    if report.samples and age > config.divergence_window:
        level, message = Level.STALE, f'no measured joint_states for {age:.1f} s'
    elif not pace.keeping_time:
        level, message = Level.WARN, ('the twin is behind real time (real-time factor '
                                      f'{pace.real_time_factor:.2f}): no valid comparison')
    values = {**values, 'lag_s': f'{report.lag:.3f}',
              'window_s': f'{config.divergence_window:g}'}
    return Health.of(DIVERGENCE, level, message, values, HARDWARE_ID)


class TwinStatus:
    """Refused inputs over a trailing window of their stamps, and the latest physics error."""

    def __init__(self, window: float = 1.0) -> None:
        """Count refusals over the last ``window`` seconds (the loop's window)."""
        self.window = 0.0
        self.retime(window)
        #: Why the latest physics step failed ('' once one succeeds).
        self.error = ''
        #: (stamp of the first, count, reason of the last) per bucket, oldest first.
        self._refusals: deque[tuple[float, int, str]] = deque()

    def retime(self, window: float) -> None:
        """A new window [s]; the refusals noted so far are kept."""
        if not (math.isfinite(window) and window > 0):
            raise SimConfigError(f'refusal window {window} s must be > 0')
        self.window = window

    def refuse(self, reason: str, now: float) -> None:
        """Note one refused input message at clock time ``now`` [s]."""
        log = self._refusals
        if log and 0.0 <= now - log[-1][0] < _REFUSAL_BUCKET:
            stamp, count, _ = log.pop()
            log.append((stamp, count + 1, reason))
        else:
            log.append((now, 1, reason))
        while log and log[0][0] <= now - self.window:
            log.popleft()

    def refusals(self, now: float) -> tuple[int, str]:
        """The inputs refused in the window ending at ``now`` [s]: how many, the last reason."""
        recent = [(count, reason) for stamp, count, reason in self._refusals
                  if stamp > now - self.window]
        return sum(c for c, _ in recent), recent[-1][1] if recent else ''

    def statuses(self, config: TwinConfig, stats: LoopStats, now: float,
                 report: DivergenceReport | None = None, sim_time: float = 0.0) -> list[Health]:
        """
        The statuses at clock time ``now`` [s] of the loop window ``stats``: pure.

        The divergence status is there when a ``report`` is given (mode twin), judged at sim time
        ``sim_time`` [s] with the window's pace.
        """
        refused, last = self.refusals(now)
        healths = [simulation_health(config, stats, refused, last, self.error)]
        if report is not None:
            healths.append(comparison_health(report, sim_time, config, stats.pace))
        return healths
