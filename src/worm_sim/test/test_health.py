"""The twin's health rules and what the node notes for them, without a node or a world."""

from dataclasses import replace

from worm_description.health import Level
from worm_sim.config import TwinConfig
from worm_sim.divergence import DivergenceMonitor, DivergenceReport
from worm_sim.health import (
    comparison_health,
    divergence_health,
    loop_health,
    simulation_health,
    TwinStatus,
)
from worm_sim.twin_loop import LoopStats, Pace, TickLoop


STATS = LoopStats(sim_time=12.0, wall=1.0, real_time_factor=1.0, cpu_fraction=0.25, ticks=50,
                  overruns=0, overruns_total=2, dropped=0.0, dropped_total=0.0,
                  tick_mean=0.002, tick_max=0.004, keeping_time=True)
BEHIND = replace(STATS, real_time_factor=0.8, dropped=0.2, dropped_total=0.2, keeping_time=False)
TWIN = TwinConfig(mode='twin', divergence_threshold=0.05, divergence_window=2.0)


def _report(offset: float, until: float) -> DivergenceReport:
    """Measurements ``offset`` rad off the twin every 0.1 s up to sim time ``until``."""
    monitor = DivergenceMonitor(5, window=2.0, threshold=0.05)
    for k in range(int(until * 10) + 1):
        report = monitor.update(0.1 * k, [0.0] * 5, [offset] * 5)
    return report


def test_simulation_status_leads_with_the_setup_then_the_loop_figures() -> None:
    health = simulation_health(TWIN, STATS)
    assert (health.name, health.level, health.hardware_id) == ('simulation', Level.OK, 'worm_sim')
    assert health.message == 'running, real-time factor 1.00'
    keys = [k for k, _ in health.values]
    assert keys[:3] == ['mode', 'physics_rate_hz', 'solver_iterations']
    values = health.as_dict()
    assert values['mode'] == 'twin' and values['overruns'] == '2' and values['ticks'] == '50'


def test_simulation_status_is_an_error_while_the_physics_fails_and_warns_on_refusals() -> None:
    failed = simulation_health(TWIN, STATS, error='physics step failed: boom')
    assert failed.level is Level.ERROR and failed.message == 'physics step failed: boom'
    refused = simulation_health(TWIN, STATS, refused=3, last_refusal='bad names')
    assert refused.level is Level.WARN
    assert refused.message == '3 input message(s) refused: bad names'
    assert refused.as_dict()['refused_messages'] == '3'


def test_comparison_follows_the_window_verdict_while_measurements_arrive() -> None:
    health = comparison_health(_report(0.2, 3.0), now=3.0, config=TWIN, pace=Pace())
    assert health.name == 'divergence' and health.level is Level.WARN
    assert 'twin diverges: RMS 0.2000 rad' in health.message
    assert health.as_dict()['window_s'] == '2' and health.as_dict()['samples'] == '21'
    assert comparison_health(_report(0.0, 3.0), 3.0, TWIN, Pace()).level is Level.OK


def test_comparison_is_stale_once_measurements_stop_for_longer_than_the_window() -> None:
    report = _report(0.0, 3.0)
    assert comparison_health(report, 5.0, TWIN, Pace()).level is Level.OK     # 2.0 s: not yet
    stale = comparison_health(report, 5.5, TWIN, Pace())
    assert stale.level is Level.STALE and stale.message == 'no measured joint_states for 2.5 s'


def test_comparison_warns_that_a_twin_behind_real_time_compares_nothing() -> None:
    behind = Pace(keeping_time=False, real_time_factor=0.8, dropped=0.2)
    health = comparison_health(_report(0.0, 3.0), 3.0, TWIN, behind)
    assert health.level is Level.WARN
    assert health.message == ('the twin is behind real time (real-time factor 0.80): no valid '
                              'comparison')
    # Staleness wins: no measurement at all says more than the pace.
    assert comparison_health(_report(0.0, 3.0), 9.0, TWIN, behind).level is Level.STALE


def test_comparison_without_any_measurement_is_stale_whatever_the_time() -> None:
    empty = DivergenceMonitor(5, 2.0, 0.05).report()
    health = comparison_health(empty, 100.0, TWIN, Pace())
    assert health.level is Level.STALE and health.message == 'no measured joint states yet'


def test_the_divergence_window_warns_above_the_threshold_and_is_stale_when_empty() -> None:
    assert divergence_health(0, 0, 0.1, 0)[0] is Level.STALE
    level, message, values = divergence_health(0.2, 0.3, 0.1, 5)
    assert level is Level.WARN and 'twin diverges' in message
    assert values == {'rms_rad': '0.20000', 'max_rad': '0.30000', 'threshold_rad': '0.10000',
                      'samples': '5'}


def test_the_loop_warns_only_in_real_time_when_behind() -> None:
    assert loop_health(BEHIND, real_time=True)[0] is Level.WARN
    level, message, _ = loop_health(replace(BEHIND, keeping_time=True), real_time=False)
    assert level is Level.OK and message == 'running, real-time factor 0.80'


def test_status_counts_refusals_over_a_trailing_window_of_their_stamps() -> None:
    status = TwinStatus(window=1.0)
    status.refuse('first', 10.0)
    status.refuse('second', 10.5)
    sim, = status.statuses(TWIN, BEHIND, now=10.9)
    assert sim.as_dict()['refused_messages'] == '2' and sim.as_dict()['last_refusal'] == 'second'
    assert sim.level is Level.WARN and 'falling behind real time' in sim.message
    assert status.refusals(11.2) == (1, 'second')          # the first has left the window
    sim, = status.statuses(TWIN, STATS, now=12.0)
    assert sim.as_dict()['refused_messages'] == '0' and sim.as_dict()['last_refusal'] == ''
    assert sim.level is Level.OK


def test_a_flood_of_refusals_is_counted_in_few_entries() -> None:
    status = TwinStatus(window=1.0)
    for k in range(10_000):
        status.refuse(f'bad {k}', 5.0 + k * 1e-4)
    assert status.refusals(5.9999) == (10_000, 'bad 9999')
    assert len(status._refusals) <= 101


def test_status_adds_the_comparison_when_given_a_report() -> None:
    status = TwinStatus()
    status.error = 'physics step failed: boom'
    sim, div = status.statuses(TWIN, BEHIND, 1.0, _report(0.0, 3.0), sim_time=3.0)
    assert (sim.name, div.name) == ('simulation', 'divergence')
    assert sim.level is Level.ERROR and div.level is Level.WARN   # the error stays until a step


def test_reading_health_changes_nothing() -> None:
    clock = [0.0]
    loop = TickLoop(500.0, 50.0, max_catch_up=0.1, window=1.0, wall=lambda: clock[0],
                    cpu=lambda: 0.5 * clock[0])
    status = TwinStatus(window=1.0)
    for k in range(80):
        clock[0] = 0.02 * k
        steps = loop.steps_due(clock[0] + (0.5 if k >= 70 else 0.0))     # a stall at k = 70
        if steps:
            loop.done(steps, 0.001)
        if k % 7 == 0:
            status.refuse(f'bad {k}', clock[0])
    report = _report(0.1, 1.5)
    before = (loop.pace, loop.stats(), loop.steps, loop.dropped, status.refusals(2.0))
    reads = [status.statuses(TWIN, loop.stats(2.0), 2.0, report, 1.5) for _ in range(3)]
    assert reads[0] == reads[1] == reads[2]
    assert (loop.pace, loop.stats(), loop.steps, loop.dropped, status.refusals(2.0)) == before
    sim, div = reads[0]
    assert sim.level is Level.WARN and not loop.pace.keeping_time
    assert div.message.startswith('the twin is behind real time')
