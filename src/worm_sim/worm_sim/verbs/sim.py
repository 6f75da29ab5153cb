"""
``worm sim``: the robot's URDF and the thesis' simulation experiments.

- ``worm sim urdf [--out F]``: regenerate the URDF from ``worm_description.robot`` (default: the
  checked-in ``src/worm_sim/urdf/worm.urdf``; ``--out -`` prints it).
- ``worm sim surfaces [--step M] [--cycles N] [--transition T] [--json]``: Table 6.2 in the sim.
- ``worm sim steps [--surface S] [--cycles N] [--transition T] [--servo-range] [--json]``:
  Table 6.1 in the sim.
- ``worm sim convergence [--json]``: the solver study behind the physics settings, the twin
  node's (from TwinConfig's defaults) and the experiments' (PhysicsConfig's) marked; a line per
  setting on stderr as it completes (on a terminal also the one running), the table at the end.

PyBullet (and everything importing it) is imported inside the sub-commands, so loading this verb
module, as every ``worm`` command does, stays light and silent.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import asdict
import json
import math
import sys
import time
from typing import Any, TextIO, TYPE_CHECKING

from worm_sim.urdf import robot_urdf, source_urdf_path, write_urdf


if TYPE_CHECKING:
    from worm_sim.convergence import ConvergenceRow, SolverSetting
    from worm_sim.world import PhysicsConfig


__all__ = ['register']


def _physics(args: argparse.Namespace) -> PhysicsConfig:
    from worm_sim.world import PhysicsConfig
    default = PhysicsConfig()
    return PhysicsConfig(rate=default.rate if args.rate is None else args.rate,
                         solver_iterations=(default.solver_iterations if args.iterations is None
                                            else args.iterations),
                         solver_residual_threshold=(default.solver_residual_threshold
                                                    if args.residual is None else args.residual))


def _dump(rows: list[Any], extra: dict[str, Any] | None = None,
          per_row: Callable[[Any], dict[str, Any]] | None = None) -> None:
    def clean(v: Any) -> Any:
        return None if isinstance(v, float) and not math.isfinite(v) else v
    data = [{k: clean(v) for k, v in {**asdict(r), **(per_row(r) if per_row else {})}.items()}
            for r in rows]
    print(json.dumps({'rows': data, **(extra or {})}, indent=2))


def _urdf(args: argparse.Namespace) -> int:
    if args.out == '-':
        sys.stdout.write(robot_urdf())
        return 0
    print(f'wrote {write_urdf(args.out or source_urdf_path())}')
    return 0


def _surfaces(args: argparse.Namespace) -> int:
    from worm_sim.experiments import surfaces_table
    rows = surfaces_table(args.step, args.cycles, args.phase_time, _physics(args),
                          _transition(args))
    if args.json:
        _dump(rows)
        return 0
    print(f'η = {args.step * 100:g} cm, {args.cycles} cycles, phase time {args.phase_time:g} s, '
          f'{args.transition} transitions; cm per cycle (μk run; μs run as sensitivity)')
    print(f'{"surface":14s} {"μs":>4s} {"μk":>5s} {"head":>6s} {"tail":>6s} {"centre":>6s} '
          f'{"head@μs":>7s} {"bound":>6s} {"Isaac":>6s} {"real":>5s}')
    for r in rows:
        print(f'{r.surface:14s} {r.mu_static:4.2f} {r.mu_kinetic:5.2f} {r.head * 100:6.3f} '
              f'{r.tail * 100:6.3f} {r.centre * 100:6.3f} {r.head_at_mu_static * 100:7.3f} '
              f'{r.kinematic_bound * 100:6.3f} {r.isaac * 100:6.2f} {r.real * 100:5.1f}')
    return 0


def _steps(args: argparse.Namespace) -> int:
    from worm_description.robot import default_robot
    from worm_sim.experiments import mean_abs_error, steps_table
    robot = default_robot()
    if args.servo_range:
        n = robot.n_joints
        robot = robot.with_overrides({'lower_limits': [-math.pi] * n,
                                      'upper_limits': [math.pi] * n})
    rows = steps_table(args.surface, args.cycles, args.phase_time, _physics(args),
                       _transition(args), robot)
    ours, isaac = mean_abs_error(rows)
    if args.json:
        _dump(rows, {'mean_abs_error': ours, 'isaac_mean_abs_error': isaac})
        return 0
    print(f'surface {args.surface}, {args.cycles} cycles, phase time {args.phase_time:g} s, '
          f'{args.transition} transitions, joint limits '
          f'{"= the servo range" if args.servo_range else "±90°"} [cm]')
    print(f'{"η":>5s} {"θ°":>6s} {"actual":>7s} {"error":>7s} {"Isaac":>7s} {"e_Isaac":>7s}')
    for r in rows:
        if r.reason:
            print(f'{r.desired * 100:5.1f} {"—":>6s} not run: {r.reason}')
            continue
        print(f'{r.desired * 100:5.1f} {math.degrees(r.theta):6.2f} {r.actual * 100:7.3f} '
              f'{r.error * 100:+7.3f} {r.isaac_actual * 100:7.3f} {r.isaac_error * 100:+7.3f}')
    print(f'mean |error| over the rows run: ours {ours * 100:.3f} cm, Isaac {isaac * 100:.3f} cm')
    return 0


def _convergence(args: argparse.Namespace) -> int:
    from worm_sim.config import TwinConfig
    from worm_sim.convergence import convergence_grid, convergence_study
    from worm_sim.world import PhysicsConfig
    grid = convergence_grid({'twin node': TwinConfig().physics, 'experiments': PhysicsConfig()})
    rows = convergence_study(grid, step=args.step, cycles=args.cycles,
                             progress=_ConvergenceProgress(sys.stderr, len(grid)))
    if args.json:
        _dump(rows, per_row=lambda r: {'cpu_per_sim_second': r.cpu_per_sim_second})
        return 0
    print(f'η = {args.step * 100:g} cm, {args.cycles} cycles, phase time 1 s; mean head '
          'displacement per cycle; CPU of this process')
    print(f'{"rate":>5s} {"iterations":>10s} {"residual":>8s} {"wood [cm]":>9s} '
          f'{"smooth fabric [cm]":>18s} {"CPU µs/step":>11s} {"CPU ms per sim s":>16s}  use')
    for r in rows:
        d = r.displacement
        print(f'{r.rate:5.0f} {r.iterations:10d} {r.residual:8.0e} {d["wood"] * 100:9.3f} '
              f'{d["smooth_fabric"] * 100:18.3f} {r.step_cost * 1e6:11.0f} '
              f'{r.cpu_per_sim_second * 1e3:16.0f}  {r.use}'.rstrip())
    return 0


class _ConvergenceProgress:
    """A line per setting on ``stream`` as it completes; on a terminal also the one running."""

    def __init__(self, stream: TextIO, total: int) -> None:
        self._stream, self._total = stream, total
        self._tty = stream.isatty()
        self._started = time.monotonic()

    def __call__(self, index: int, setting: SolverSetting, row: ConvergenceRow | None) -> None:
        head = f'[{index + 1}/{self._total}] {setting.describe()}'
        if row is None:
            self._started = time.monotonic()
            if self._tty:
                self._stream.write(f'\r\x1b[K{head} …')
                self._stream.flush()
            return
        took = time.monotonic() - self._started
        figures = ', '.join(f'{name.replace("_", " ")} {d * 100:.3f} cm'
                            for name, d in row.displacement.items())
        line = (f'{head}: {figures}, {row.step_cost * 1e6:.0f} µs/step, '
                f'{row.cpu_per_sim_second * 1e3:.0f} ms CPU per sim s ({took:.1f} s)')
        self._stream.write(f'\r\x1b[K{line}\n' if self._tty else f'{line}\n')
        self._stream.flush()


def _transition(args: argparse.Namespace) -> Any:
    from worm_gait.transitions import Transition
    return Transition[args.transition.upper()]


def _run_options(p: argparse.ArgumentParser, cycles: int) -> None:
    p.add_argument('--cycles', type=int, default=cycles, help='gait cycles per run')
    p.add_argument('--transition', choices=('joint', 'anchored'), default='joint',
                   help='joint paths between key poses: joint-uniform (the thesis) or anchored')
    p.add_argument('--phase-time', type=float, default=1.0, help='seconds per transition')
    p.add_argument('--rate', type=float, default=None,
                   help='physics rate [Hz] (default: PhysicsConfig, 1 kHz)')
    p.add_argument('--iterations', type=int, default=None,
                   help='solver iterations (default: PhysicsConfig, 200)')
    p.add_argument('--residual', type=float, default=None,
                   help='solver residual threshold (default: PhysicsConfig)')
    p.add_argument('--json', action='store_true', help='print JSON')


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm sim`` and its sub-commands."""
    parser = subparsers.add_parser('sim', help='PyBullet twin: URDF and the thesis experiments')
    sub = parser.add_subparsers(dest='sim_command', metavar='COMMAND', required=True)
    urdf = sub.add_parser('urdf', help='regenerate the URDF from worm_description.robot')
    urdf.add_argument('--out', default=None,
                      help='output file (default: src/worm_sim/urdf/worm.urdf; - for stdout)')
    urdf.set_defaults(func=_urdf)
    surfaces = sub.add_parser('surfaces', help='Table 6.2: displacement per cycle per surface')
    surfaces.add_argument('--step', type=float, default=0.02, help='step length η [m]')
    _run_options(surfaces, 5)
    surfaces.set_defaults(func=_surfaces)
    steps = sub.add_parser('steps', help='Table 6.1: achieved step per η on one surface')
    steps.add_argument('--surface', default='wood', help='preset name (default wood)')
    steps.add_argument('--servo-range', action='store_true',
                       help="joint limits = the servo's 0..1000 units about the homes "
                            '(default: also ±90°)')
    _run_options(steps, 3)
    steps.set_defaults(func=_steps)
    conv = sub.add_parser('convergence',
                          help='solver study: rate × iterations × residual (progress on stderr)')
    conv.add_argument('--step', type=float, default=0.02, help='step length η [m]')
    conv.add_argument('--cycles', type=int, default=2, help='gait cycles per run')
    conv.add_argument('--json', action='store_true', help='print JSON')
    conv.set_defaults(func=_convergence)
