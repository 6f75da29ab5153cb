"""
The twin node's health rules: the simulation loop and, in mode twin, the divergence.

Pure functions of a snapshot returning :class:`~worm_description.health.Health` (the
diagnostic_updater pattern), and :class:`TwinStatus`, what the node notes between two
``/diagnostics`` windows. The node publishes them as ``'<node>: simulation'`` and
``'<node>: divergence'``. No ROS and no PyBullet import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from worm_description.health import Health, Level
from worm_sim.divergence import divergence_health, DivergenceReport
from worm_sim.twin_loop import loop_health, LoopStats, Pace, pace


if TYPE_CHECKING:
    from worm_sim.config import TwinConfig


__all__ = ['DIVERGENCE', 'HARDWARE_ID', 'SIMULATION', 'TwinStatus', 'comparison_health',
           'simulation_health']

#: Status names (the node prefixes its name) and the hardware they are about.
SIMULATION, DIVERGENCE, HARDWARE_ID = 'simulation', 'divergence', 'worm_sim'


def simulation_health(config: TwinConfig, stats: LoopStats, real_time: bool, refused: int = 0,
                      last_refusal: str = '', error: str = '') -> Health:
    """The loop over one window (:func:`~worm_sim.twin_loop.loop_health`) and its setup."""
    level, message, values = loop_health(stats, real_time, refused, last_refusal, error)
    setup = {'mode': config.mode.value, 'physics_rate_hz': f'{config.physics_rate:g}',
             'solver_iterations': str(config.solver_iterations)}
    return Health.of(SIMULATION, level, message, {**setup, **values}, HARDWARE_ID)


def comparison_health(report: DivergenceReport, now: float, config: TwinConfig,
                      pace: Pace) -> Health:
    """
    Whether the twin's comparison with the hardware holds at sim time ``now`` [s].

    The window's verdict (:func:`~worm_sim.divergence.divergence_health`), except: STALE once
    measured joint_states have stopped for longer than the window, and WARN while the twin is
    behind real time (its states are then not those of the moment the hardware was measured).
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
    """Refused inputs and the physics error since the last window, and the pace of the last."""

    def __init__(self, real_time: bool) -> None:
        """For a twin paced to real time (or as fast as possible)."""
        self.real_time = real_time
        self.refused, self.last_refusal = 0, ''
        #: Why the latest physics step failed ('' once one succeeds).
        self.error = ''
        self.pace = Pace()

    def refuse(self, reason: str) -> None:
        """Count one refused input message."""
        self.refused, self.last_refusal = self.refused + 1, reason

    def window(self, config: TwinConfig, stats: LoopStats, report: DivergenceReport | None = None,
               now: float = 0.0) -> list[Health]:
        """
        The statuses of the window ``stats`` closes; the refusal count starts again.

        The divergence status is there when a ``report`` is given (mode twin), at sim time ``now``
        [s]; the window's pace is kept for ``twin/divergence`` until the next.
        """
        self.pace = pace(stats, self.real_time)
        healths = [simulation_health(config, stats, self.real_time, self.refused,
                                     self.last_refusal, self.error)]
        if report is not None:
            healths.append(comparison_health(report, now, config, self.pace))
        self.refused, self.last_refusal = 0, ''
        return healths
