"""
``worm gait``: the gait's inverse kinematics, Table 6.1 and a plot of one cycle.

``worm gait ik --step 0.02 [--json]`` prints θ for step length η or why the robot cannot (exit 1).
``worm gait table [--json]`` prints thesis Table 6.1 with θ recomputed.
``worm gait plot --step 0.02 --out cycle.png`` draws one cycle (Figure 6.4, Figures 3.2–3.3).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from worm_description.robot import default_robot
from worm_gait.cycle import min_phase_time, plan_cycle
from worm_gait.gaits import Direction, displacement_upper_bound
from worm_gait.ik import solve_step
from worm_gait.table import reproduce_table
from worm_gait.trajectory import Profile
from worm_gait.transitions import Transition


__all__ = ['register']


def _ik(args: argparse.Namespace) -> int:
    robot = default_robot()
    result = solve_step(args.step, robot)
    doc = {'step_length': result.step_length, 'success': result.success,
           'hump_angle_rad': result.hump_angle, 'hump_angle_deg': result.hump_angle_deg,
           'reason': result.reason}
    if result.success:
        phase_time = min_phase_time(result.hump_angle, robot)
        bound = displacement_upper_bound(args.step, robot.pitch, robot.n_joints)
        doc['min_phase_time'], doc['displacement_upper_bound'] = phase_time, bound
    if args.json:
        print(json.dumps({k: (None if isinstance(v, float) and math.isnan(v) else v)
                          for k, v in doc.items()}))
    elif result.success:
        print(f'η = {args.step:g} m → θ = {result.hump_angle_deg:.4f}° '
              f'({result.hump_angle:.6f} rad)')
        print(f'shortest phase time (cubic, rated servo speed): {phase_time:.3f} s; '
              f'kinematic upper bound per cycle: {bound * 100:.3f} cm')
    if not result.success:
        print(f'worm gait ik: refused: {result.reason}', file=sys.stderr)
        return 1
    return 0


def _table(args: argparse.Namespace) -> int:
    rows = reproduce_table(default_robot())
    if args.json:
        print(json.dumps([r.to_dict() for r in rows], indent=2))
        return 0
    print(f'{"η [cm]":>7} {"θ ours [°]":>10} {"θ thesis [°]":>12} {"diff [°]":>9}  reachable')
    for r in rows:
        print(f'{r.step_length * 100:7.1f} {r.theta_ours_deg:10.4f} {r.theta_thesis_deg:12.2f} '
              f'{r.difference_deg:+9.4f}  {"yes" if r.reachable else "no: " + r.reason}')
    return 0


def _plot(args: argparse.Namespace) -> int:
    from worm_gait.plotting import plot_cycle

    robot = default_robot()
    direction = Direction.TAIL_FORWARD if args.direction == 'tail' else Direction.HEAD_FORWARD
    profile = Profile.QUINTIC if args.quintic else Profile.CUBIC
    plan = plan_cycle(args.step, args.phase_time, robot, direction, profile,
                      Transition[args.transition.upper()])
    if not plan.success:
        print(f'worm gait plot: refused: {plan.reason}', file=sys.stderr)
        return 1
    print(f'wrote {plot_cycle(plan, args.out, robot, args.rate)}')
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm gait`` and its sub-commands."""
    parser = subparsers.add_parser('gait', help='gait IK, Table 6.1 and cycle plots')
    sub = parser.add_subparsers(dest='gait_command', metavar='COMMAND', required=True)
    ik = sub.add_parser('ik', help='hump angle θ for a step length η')
    ik.add_argument('--step', type=float, required=True, help='step length η [m]')
    ik.add_argument('--json', action='store_true', help='print JSON')
    ik.set_defaults(func=_ik)
    table = sub.add_parser('table', help='thesis Table 6.1 reproduced')
    table.add_argument('--json', action='store_true', help='print JSON')
    table.set_defaults(func=_table)
    plot = sub.add_parser('plot', help='draw one cycle: joint angles and key-pose shapes')
    plot.add_argument('--step', type=float, required=True, help='step length η [m]')
    plot.add_argument('--out', default='cycle.png', help='output PNG (default: cycle.png)')
    plot.add_argument('--phase-time', type=float, default=1.0, help='seconds per transition')
    plot.add_argument('--direction', choices=['head', 'tail'], default='head',
                      help='head-forward (home→A→B→home) or tail-forward (reverse)')
    plot.add_argument('--quintic', action='store_true', help='quintic instead of cubic')
    plot.add_argument('--transition', choices=['joint', 'anchored'], default='joint',
                      help='joint paths between key poses (docs/gait.md)')
    plot.add_argument('--rate', type=float, default=200.0, help='sample rate [Hz]')
    plot.set_defaults(func=_plot)
