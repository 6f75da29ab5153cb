"""The twin loop's own window: the pace at every tick, and statistics read without a change."""

import pytest

from worm_sim.twin_loop import TickLoop


def _run(loop: TickLoop, ticks: range, period: float = 0.02, offset: float = 0.0) -> None:
    for k in ticks:
        steps = loop.steps_due(offset + period * k)
        if steps:
            loop.done(steps, 0.001)


def test_a_window_not_yet_full_is_judged_on_dropped_time_alone() -> None:
    loop = TickLoop(500.0, 50.0, window=1.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    loop.done(loop.steps_due(0.0), 0.0)
    loop.done(loop.steps_due(0.0219), 0.0)     # 10 steps in 21.9 ms: rounding, not lateness
    assert loop.pace.real_time_factor == pytest.approx(0.913, abs=1e-3)
    assert loop.pace.keeping_time and loop.stats().keeping_time


def test_the_pace_is_that_of_the_window_ending_at_the_latest_tick() -> None:
    loop = TickLoop(500.0, 50.0, max_catch_up=0.1, window=1.0, wall=lambda: 0.0,
                    cpu=lambda: 0.0)
    _run(loop, range(100))
    assert loop.pace.keeping_time and loop.pace.real_time_factor == pytest.approx(1.0)
    _run(loop, range(1), offset=2.48)          # a 0.5 s stall: 0.4 s dropped
    assert not loop.pace.keeping_time and loop.pace.dropped == pytest.approx(0.4)
    stats = loop.stats()
    assert stats.pace == loop.pace and stats.dropped == pytest.approx(0.4)


def test_statistics_of_a_stalled_loop_have_no_tick_and_are_behind() -> None:
    loop = TickLoop(500.0, 50.0, window=1.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    _run(loop, range(100))
    assert loop.stats(1.98).ticks == 50 and loop.stats(1.98).keeping_time
    stalled = loop.stats(3.5)
    assert (stalled.ticks, stalled.real_time_factor, stalled.keeping_time) == (0, 0.0, False)
    assert loop.pace.keeping_time              # the latest tick's window is unchanged


def test_as_fast_as_possible_the_loop_always_keeps_time() -> None:
    clock = [0.0]
    loop = TickLoop(500.0, 50.0, real_time=False, window=1.0, wall=lambda: clock[0],
                    cpu=lambda: 0.0)
    for k in range(20):
        clock[0] = 0.1 * k                     # ten times slower than real time
        loop.done(loop.steps_due(clock[0]), 0.1)
    assert loop.pace.keeping_time and loop.pace.real_time_factor == pytest.approx(0.2)
    assert loop.stats().overruns == 0


def test_a_new_window_length_applies_from_the_next_tick() -> None:
    loop = TickLoop(500.0, 50.0, window=1.0, wall=lambda: 0.0, cpu=lambda: 0.0)
    _run(loop, range(100))
    loop.retime(50.0, 0.1, 0.2)
    _run(loop, range(100, 101))
    assert loop.stats().ticks == 10
