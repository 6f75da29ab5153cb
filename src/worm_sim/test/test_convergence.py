"""``worm sim convergence``: the twin node's setting in the grid, progress, CPU per sim second."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import io
import json
from typing import Any

import pytest

from worm_sim import convergence
from worm_sim.config import TwinConfig
from worm_sim.convergence import convergence_grid, convergence_study, ConvergenceRow, SolverSetting
from worm_sim.verbs.sim import register
from worm_sim.world import PhysicsConfig


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    return parser.parse_args(['sim', 'convergence', *argv])


@pytest.fixture
def fake_runs(monkeypatch: pytest.MonkeyPatch) -> list[SolverSetting]:
    """Each setting "runs" at once: 1.9 cm on every surface, 200 µs per step."""
    ran: list[SolverSetting] = []

    def row(setting: SolverSetting, surfaces: Any, step: float, cycles: int) -> ConvergenceRow:
        ran.append(setting)
        return ConvergenceRow(setting.rate, setting.iterations, dict.fromkeys(surfaces, 0.019),
                              200e-6, setting.residual, setting.use)
    monkeypatch.setattr(convergence, 'convergence_row', row)
    return ran


def test_the_grid_marks_the_twin_nodes_setting_taken_from_its_config(
        monkeypatch: pytest.MonkeyPatch, fake_runs: list[SolverSetting],
        capsys: pytest.CaptureFixture[str]) -> None:
    @dataclass(frozen=True)
    class OtherTwin(TwinConfig):
        physics_rate: float = 333.0
        solver_iterations: int = 33

    import worm_sim.config
    monkeypatch.setattr(worm_sim.config, 'TwinConfig', OtherTwin)
    args = _args()
    assert args.func(args) == 0
    twin = [s for s in fake_runs if s.use == 'twin node']
    assert [(s.rate, s.iterations, s.residual) for s in twin] == [
        (333.0, 33, TwinConfig().solver_residual_threshold)]
    table = capsys.readouterr().out.splitlines()
    assert [line for line in table if line.endswith('twin node')] == [
        '  333         33    1e-04     1.900              1.900         200               67'
        '  twin node']


def test_the_real_twin_setting_and_the_experiments_are_each_marked_once() -> None:
    twin = TwinConfig().physics
    grid = convergence_grid({'twin node': twin, 'experiments': PhysicsConfig()})
    marked = {s.use: (s.rate, s.iterations, s.residual) for s in grid if s.use}
    assert marked == {'twin node': (twin.rate, twin.solver_iterations,
                                    twin.solver_residual_threshold),
                      'experiments': (1000.0, 200, 1e-7)}
    points = [(s.rate, s.iterations, s.residual) for s in grid]
    assert points == sorted(set(points))


def test_progress_is_a_plain_line_per_setting_on_stderr_off_a_terminal(
        fake_runs: list[SolverSetting], capsys: pytest.CaptureFixture[str]) -> None:
    args = _args()
    assert args.func(args) == 0
    out, err = capsys.readouterr()
    lines = err.splitlines()
    n = len(fake_runs)
    assert len(lines) == n and '\r' not in err and '\x1b' not in err
    assert lines[0].startswith(f'[1/{n}] 240 Hz × 50 iterations, residual 1e-07: wood 1.900 cm, '
                               'smooth fabric 1.900 cm, 200 µs/step, 48 ms CPU per sim s')
    assert sum('(twin node)' in line for line in lines) == 1
    assert 'CPU ms per sim s' in out.splitlines()[1]


def test_on_a_terminal_the_running_setting_shows_and_is_replaced_by_its_line(
        monkeypatch: pytest.MonkeyPatch, fake_runs: list[SolverSetting],
        capsys: pytest.CaptureFixture[str]) -> None:
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True
    term = Terminal()
    monkeypatch.setattr('sys.stderr', term)
    args = _args()
    assert args.func(args) == 0
    shown = term.getvalue()
    n = len(fake_runs)
    assert shown.startswith(f'\r\x1b[K[1/{n}] 240 Hz × 50 iterations, residual 1e-07 …'
                            f'\r\x1b[K[1/{n}] 240 Hz × 50 iterations, residual 1e-07: wood')
    assert shown.count('\n') == n


def test_json_rows_carry_the_cpu_per_simulated_second_and_the_use(
        fake_runs: list[SolverSetting], capsys: pytest.CaptureFixture[str]) -> None:
    args = _args('--json')
    assert args.func(args) == 0
    rows = json.loads(capsys.readouterr().out)['rows']
    twin = next(r for r in rows if r['use'] == 'twin node')
    assert twin['cpu_per_sim_second'] == pytest.approx(200e-6 * twin['rate'])


def test_a_real_setting_reports_its_progress_and_cost_per_simulated_second() -> None:
    seen: list[tuple[int, bool]] = []
    rows = convergence_study([SolverSetting(240.0, 10, 1e-4, 'quick')], surfaces=('wood',),
                             cycles=1, progress=lambda i, s, row: seen.append((i, row is None)))
    assert seen == [(0, True), (0, False)]
    (row,) = rows
    assert row.use == 'quick' and 0.0 < row.displacement['wood'] < 0.03
    assert row.cpu_per_sim_second == pytest.approx(row.step_cost * 240.0)
