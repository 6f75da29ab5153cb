"""
The solver convergence study behind the physics settings (docs/sim.md, Physics).

The gait of :func:`worm_sim.experiments.run_gait` at every setting of a grid of physics rate ×
solver iterations × residual threshold, on wood and smooth fabric: the mean head displacement per
cycle, and the CPU it costs per physics step and per simulated second. The settings in use are
marked in the grid from where they are defined (the twin node's from its config's defaults, the
experiments' from :class:`PhysicsConfig`'s), added to it when the grid lacks them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
import time

from worm_sim.experiments import run_gait
from worm_sim.world import PhysicsConfig


__all__ = ['CONVERGENCE_GRID', 'ConvergenceRow', 'Progress', 'SolverSetting', 'convergence_grid',
           'convergence_row', 'convergence_study']

#: (rate [Hz], iterations, residual threshold): PyBullet's default threshold 1e-7, then the
#: looser thresholds that let the solver stop early once converged.
CONVERGENCE_GRID: tuple[tuple[float, int, float], ...] = tuple((r, i, 1e-7) for r, i in (
    (240, 50), (240, 100), (240, 200), (500, 50), (500, 100), (500, 200), (1000, 50),
    (1000, 100), (1000, 200), (2000, 200), (2000, 400), (4000, 400))) + (
    (500, 100, 1e-5), (500, 100, 1e-4), (1000, 100, 1e-5), (1000, 200, 1e-6),
    (1000, 200, 1e-5), (1000, 200, 1e-4))


@dataclass(frozen=True)
class SolverSetting:
    """One point of the grid, and the use it is the setting of ('' for none)."""

    rate: float
    iterations: int
    residual: float
    use: str = ''

    @property
    def physics(self) -> PhysicsConfig:
        """The world's solver settings."""
        return PhysicsConfig(rate=self.rate, solver_iterations=self.iterations,
                             solver_residual_threshold=self.residual)

    def describe(self) -> str:
        """E.g. ``500 Hz × 50 iterations, residual 1e-04 (twin node)``."""
        use = f' ({self.use})' if self.use else ''
        return (f'{self.rate:g} Hz × {self.iterations} iterations, '
                f'residual {self.residual:.0e}{use}')


def convergence_grid(uses: Mapping[str, PhysicsConfig],
                     grid: Sequence[tuple[float, int, float]] = CONVERGENCE_GRID
                     ) -> list[SolverSetting]:
    """``grid`` with the settings of ``uses`` (use → physics) marked or added, in order."""
    def key(rate: float, iterations: int, residual: float) -> tuple[float, int, float]:
        return float(rate), int(iterations), float(residual)
    marks: dict[tuple[float, int, float], list[str]] = {}
    for use, physics in uses.items():
        marks.setdefault(key(physics.rate, physics.solver_iterations,
                             physics.solver_residual_threshold), []).append(use)
    points = {key(*p) for p in grid} | set(marks)
    ordered = sorted(points)   # rate, iterations, then the tightest residual first
    return [SolverSetting(*p, use=', '.join(marks.get(p, []))) for p in ordered]


@dataclass(frozen=True)
class ConvergenceRow:
    """One solver setting: mean head displacement per cycle [m] per surface, step cost [s]."""

    rate: float
    iterations: int
    displacement: dict[str, float]
    #: CPU seconds per physics step of this process, over the whole gait runs.
    step_cost: float
    residual: float = PhysicsConfig.solver_residual_threshold
    #: The use this is the setting of ('' for none), e.g. ``twin node``.
    use: str = ''

    @property
    def cpu_per_sim_second(self) -> float:
        """CPU seconds per simulated second of the gait: the step cost times the rate."""
        return self.step_cost * self.rate


#: Called before each setting runs (row None) and after it (its row), with its index from 0.
Progress = Callable[[int, SolverSetting, ConvergenceRow | None], None]


def convergence_row(setting: SolverSetting, surfaces: Sequence[str] = ('wood', 'smooth_fabric'),
                    step: float = 0.02, cycles: int = 2, settle: float = 0.2) -> ConvergenceRow:
    """Run the gait at ``setting`` on each of ``surfaces``; CPU of this process per step."""
    physics = setting.physics
    out, cost = {}, 0.0
    steps = (cycles * 3.0 + settle) * physics.rate     # three transitions of 1 s per cycle
    for name in surfaces:
        t0 = time.process_time()
        run = run_gait(step, name, cycles, physics=physics, settle=settle)
        cost += (time.process_time() - t0) / steps
        out[name] = run.mean_head
    return ConvergenceRow(setting.rate, setting.iterations, out, cost / len(surfaces),
                          setting.residual, setting.use)


def convergence_study(settings: Sequence[SolverSetting | tuple[float, int, float]],
                      surfaces: Sequence[str] = ('wood', 'smooth_fabric'), step: float = 0.02,
                      cycles: int = 2, progress: Progress | None = None) -> list[ConvergenceRow]:
    """Run the gait at every setting (or (rate, iterations, residual)) on ``surfaces``."""
    rows = []
    for i, s in enumerate(settings):
        setting = s if isinstance(s, SolverSetting) else SolverSetting(*s)
        if progress is not None:
            progress(i, setting, None)
        rows.append(convergence_row(setting, surfaces, step, cycles))
        if progress is not None:
            progress(i, setting, rows[-1])
    return rows
