"""bench/pacer.py, the sleeping pacer bench/sim_rtf.py measures (the twin node does not use it)."""

import importlib.util
from pathlib import Path
import sys
from types import ModuleType

import pytest


PACER = Path(__file__).resolve().parents[3] / 'bench' / 'pacer.py'
pytestmark = pytest.mark.skipif(not PACER.is_file(), reason=f'{PACER} is not in this checkout '
                                '(the benches live at the repository root)')


@pytest.fixture(scope='module')
def pacer() -> ModuleType:
    spec = importlib.util.spec_from_file_location('bench_pacer', PACER)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds + 0.0001  # oversleeps by 0.1 ms


def test_realtime_pacer_sleeps_to_each_tick_and_measures_lateness(pacer: ModuleType) -> None:
    clock = FakeClock()
    p = pacer.Pacer(0.01, clock=clock, sleep=clock.sleep, spin=0.0)
    for _ in range(100):
        clock.now += 0.002  # work
        p.wait()
    stats = p.stats()
    assert stats.ticks == 100 and stats.overruns == 0
    assert stats.late_p99 == pytest.approx(0.0001)
    assert stats.real_time_factor == pytest.approx(1.0, rel=0.01)


def test_pacer_counts_overruns_without_bursting(pacer: ModuleType) -> None:
    clock = FakeClock()
    p = pacer.Pacer(0.01, clock=clock, sleep=clock.sleep, spin=0.0)
    clock.now += 0.05
    p.wait()
    clock.now += 0.001
    p.wait()
    assert p.stats().overruns == 1
    assert clock.now == pytest.approx(0.06 + 0.0001, abs=1e-4)


def test_fast_pacer_never_sleeps_and_refuses_a_zero_period(pacer: ModuleType) -> None:
    clock = FakeClock()
    p = pacer.Pacer(0.01, realtime=False, clock=clock, sleep=lambda s: pytest.fail('slept'))
    for _ in range(10):
        clock.now += 0.001
        p.wait()
    assert p.stats().real_time_factor == pytest.approx(10.0)
    with pytest.raises(ValueError, match='period 0'):
        pacer.Pacer(0)
