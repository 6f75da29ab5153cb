"""Pure parts of the read cycle: the telemetry schedule and the diagnostics counter window."""

from __future__ import annotations

from worm_common.refusals import RefusalLog
from worm_driver.config import BusConfig
from worm_driver.counter_window import CounterWindow, Counts
from worm_driver.health import bus_health, BusStatus, Level, ServoStatus
from worm_driver.moves import first_move_ms, plan_moves
from worm_driver.protocol import BROADCAST_ID, Command
from worm_driver.telemetry import TelemetrySchedule


PERIOD = 0.02  # 50 Hz read cycles


def test_telemetry_runs_in_the_time_the_positions_leave_one_servo_at_a_time():
    t = TelemetrySchedule((1, 2), rate=2.0, now=0.0)
    assert t.fits(cycle_start=0.0, period=PERIOD, now=0.005, first=True)
    assert not t.done(took=0.004, now=0.009) and t.current == 2
    assert not t.fits(0.0, PERIOD, now=0.013, first=False)  # 0.013 + 0.004 > 0.8 * 0.02
    assert t.skipped == 0  # one servo was read this cycle: not a skip
    assert t.fits(0.02, PERIOD, now=0.025, first=True)
    assert t.done(took=0.004, now=0.029) and t.last_sweep == 0.029
    assert not t.due(0.5) and t.due(0.51)  # 1/rate after the sweep began (at 0.005)


def test_telemetry_is_skipped_while_positions_fill_the_cycle_then_forced_once_late():
    t = TelemetrySchedule((1, 2), rate=2.0, now=0.0)
    t.cost = 0.005
    assert not t.fits(cycle_start=0.0, period=PERIOD, now=0.012, first=True)
    assert t.skipped == 1
    assert not t.fits(0.98, PERIOD, now=0.995, first=True)  # under two periods late
    assert t.fits(1.1, PERIOD, now=1.115, first=True)       # two periods late: forced
    assert not t.fits(1.1, PERIOD, now=1.12, first=False)   # but one servo per cycle
    assert t.skipped == 2  # the forced cycle is no skip


def test_counter_window_reads_the_last_second_without_changing_it():
    w = CounterWindow(span=1.0)
    for i in range(30):
        w.record(Counts(i * 0.1, requests=10 * i, failed=i, telemetry_skipped=i // 2))
    latest = Counts(2.95, requests=295, failed=29, telemetry_skipped=14)
    assert w.since(latest) == w.since(latest)
    ratio, skipped = w.since(latest)
    assert w.cycles == 10
    assert abs(ratio - 10 / 105) < 1e-9 and skipped == 5  # from the sample at t = 1.9
    w.record(Counts(3.0, requests=3))  # a new bus: its counters start again
    assert w.since(Counts(3.1, requests=13, failed=1)) == (0.1, 0)


def test_bus_health_warns_when_telemetry_is_behind_and_says_why():
    behind = BusStatus('/dev/x', 'active', True, telemetry_skipped=12, telemetry_age=1.4,
                       read_cycles=50)
    health = bus_health(behind)
    assert health.level is Level.WARN
    assert health.message == ('telemetry skipped in 12 of 50 read cycles, positions first '
                              '(last full sweep 1.4 s ago)')
    assert health.as_dict()['telemetry_skipped'] == '12'
    now_and_then = BusStatus('/dev/x', 'active', True, telemetry_skipped=3, read_cycles=50)
    assert bus_health(now_and_then).level is Level.OK
    assert bus_health(now_and_then).message.startswith('active; telemetry skipped in 3 of 50')
    assert bus_health(BusStatus('/dev/x', 'active', True)).message == 'active'


def test_unnamed_joints_keep_a_held_target_or_hold_their_measured_position():
    status = {1: ServoStatus(1, 'a', position=500), 2: ServoStatus(2, 'b', position=420),
              3: ServoStatus(3, 'c', position=None)}
    plan = plan_moves((1, 2, 3), {1: 510}, {}, status, {1: True, 2: False, 3: True}, 100)
    assert plan.started == (1, 2) and plan.targets == {1: 510, 2: 420}
    assert (2, Command.LOAD_OR_UNLOAD_WRITE, (1,)) in plan.batch
    assert (BROADCAST_ID, Command.MOVE_START, ()) not in plan.batch  # 3 was left out
    held = plan_moves((1, 2, 3), {1: 510}, {2: 430}, status, dict.fromkeys((1, 2, 3), True), 50)
    assert held.targets[2] == 430


def test_a_first_move_takes_as_long_as_the_speed_limit_needs():
    config = BusConfig(first_move_speed=1.0, move_time_ms=100)
    assert first_move_ms(config, {1: 510}, {1: 500}) == 100        # 10 units: the floor
    assert first_move_ms(config, {1: 739}, {1: 500}) == 1002       # 239 units ~ 1.0 rad
    assert first_move_ms(config, {1: 739}, {1: None}) == 4189      # unknown: 1000 units


def test_refusals_log_each_reason_once_then_one_line_per_two_seconds():
    log = RefusalLog(period=2.0)
    reasons = ['nan', 'nan', 'unknown', 'nan'] + ['unknown'] * 20  # one each 0.25 s
    lines = [(t * 0.25, log.note(reason, t * 0.25)) for t, reason in enumerate(reasons)]
    logged = [(t, line) for t, line in lines if line is not None]
    assert logged[:2] == [(0.0, 'refused a joint_commands message: nan'),
                          (0.5, 'refused a joint_commands message: unknown')]
    assert [t for t, _ in logged[2:]] == [2.5, 4.5]  # not at 0.25 or 0.75
    assert logged[2][1].endswith('unknown (11 refused so far)') and log.count == 24
