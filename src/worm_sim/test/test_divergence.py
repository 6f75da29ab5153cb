import numpy as np
import pytest

from worm_description.health import Level
from worm_sim.divergence import divergence_health, DivergenceMonitor, estimate_lag
from worm_sim.errors import SimConfigError
from worm_sim.pacing import Pacer


def test_lag_estimate_finds_a_known_delay() -> None:
    t = np.arange(0, 2, 0.02)
    twin = np.sin(3 * t)[:, None].repeat(2, axis=1)
    measured = np.sin(3 * (t - 0.1))[:, None].repeat(2, axis=1)
    assert estimate_lag(t, twin, measured, 0.3) == pytest.approx(0.1, abs=0.011)


def test_monitor_keeps_only_the_window() -> None:
    mon = DivergenceMonitor(2, window=1.0, threshold=0.1)
    for k in range(10):
        report = mon.update(0.5 * k, [0, 0], [1.0 if k < 5 else 0.0, 0])
    assert report.samples == 3
    assert report.rms_all == 0.0 and report.level is Level.OK


def test_health_is_stale_without_samples_and_warns_above_threshold() -> None:
    assert divergence_health(0, 0, 0.1, 0)[0] is Level.STALE
    level, message, values = divergence_health(0.2, 0.3, 0.1, 5)
    assert level is Level.WARN and '0.2000' in message and values['samples'] == '5'


def test_monitor_refuses_bad_settings_and_sizes() -> None:
    with pytest.raises(SimConfigError, match='window 0'):
        DivergenceMonitor(5, 0, 0.1)
    with pytest.raises(SimConfigError, match='needs 5 joint positions'):
        DivergenceMonitor(5, 1, 0.1).update(0, [0] * 4, [0] * 5)


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds + 0.0001  # oversleeps by 0.1 ms


def test_realtime_pacer_sleeps_to_each_tick_and_measures_lateness() -> None:
    clock = FakeClock()
    pacer = Pacer(0.01, clock=clock, sleep=clock.sleep, spin=0.0)
    for _ in range(100):
        clock.now += 0.002  # work
        pacer.wait()
    stats = pacer.stats()
    assert stats.ticks == 100 and stats.overruns == 0
    assert stats.late_p99 == pytest.approx(0.0001)
    assert stats.real_time_factor == pytest.approx(1.0, rel=0.01)


def test_pacer_counts_overruns_without_bursting() -> None:
    clock = FakeClock()
    pacer = Pacer(0.01, clock=clock, sleep=clock.sleep, spin=0.0)
    clock.now += 0.05
    pacer.wait()
    clock.now += 0.001
    pacer.wait()
    assert pacer.stats().overruns == 1
    assert clock.now == pytest.approx(0.06 + 0.0001, abs=1e-4)


def test_fast_pacer_never_sleeps() -> None:
    clock = FakeClock()
    pacer = Pacer(0.01, realtime=False, clock=clock, sleep=lambda s: pytest.fail('slept'))
    for _ in range(10):
        clock.now += 0.001
        pacer.wait()
    assert pacer.stats().real_time_factor == pytest.approx(10.0)
    with pytest.raises(SimConfigError, match='period 0'):
        Pacer(0)
