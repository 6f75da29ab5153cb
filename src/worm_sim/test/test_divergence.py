import numpy as np
import pytest

from worm_description.health import Level
from worm_sim.divergence import DivergenceMonitor, estimate_lag
from worm_sim.errors import SimConfigError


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


def test_monitor_refuses_bad_settings_and_sizes() -> None:
    with pytest.raises(SimConfigError, match='window 0'):
        DivergenceMonitor(5, 0, 0.1)
    with pytest.raises(SimConfigError, match='needs 5 joint positions'):
        DivergenceMonitor(5, 1, 0.1).update(0, [0] * 4, [0] * 5)


def test_monitor_retunes_window_and_threshold_or_refuses_them() -> None:
    mon = DivergenceMonitor(1, window=1.0, threshold=0.5)
    report = mon.update(0.0, [0.0], [0.2])
    assert report.level is Level.OK
    mon.retune(2.0, 0.1)
    assert mon.report().level is Level.WARN and mon.window == 2.0
    with pytest.raises(SimConfigError, match='window -1 s must be > 0'):
        mon.retune(-1, 0.1)
    with pytest.raises(SimConfigError, match='threshold nan rad'):
        mon.retune(1.0, float('nan'))
    assert (mon.window, mon.threshold) == (2.0, 0.1)
