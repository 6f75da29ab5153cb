"""``worm bag compare`` and ``worm bag calibrate``: added to worm_bag's ``bag`` verb."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.report import to_dict, to_markdown


__all__ = ['add_calibrate', 'add_compare']


def add_compare(sub: Any) -> None:
    """Add ``compare`` to the ``bag`` sub-commands."""
    p = sub.add_parser('compare', help='compare joint states, displacement and tracking')
    p.add_argument('bag', help='bag directory')
    p.add_argument('bag2', nargs='?', help='second run: compare the same topic in both')
    p.add_argument('--a', dest='topic_a', help='joint states a (default /worm/joint_states)')
    p.add_argument('--b', dest='topic_b',
                   help='joint states b (default /worm/twin/joint_states, or --a with BAG2)')
    p.add_argument('--odom', default='/worm/odom')
    p.add_argument('--gait-status', default='/worm/gait/status')
    p.add_argument('--controller-state', default='/worm/controller/state')
    p.add_argument('--max-lag', type=float, default=1.0, help='lag search range ± [s]')
    p.add_argument('--json', action='store_true', help='print JSON instead of Markdown')
    p.add_argument('--plots', metavar='DIR', help='write PNG figures into DIR')
    p.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    options = CompareOptions(args.topic_a, args.topic_b, args.odom, args.gait_status,
                             args.controller_state, args.max_lag)
    report = build_report(args.bag, args.bag2, options)
    if args.json:
        print(json.dumps(to_dict(report), indent=2))
    else:
        print(to_markdown(report), end='')
    if args.plots:
        from worm_analysis.plots import write_plots

        for path in write_plots(report, args.plots):
            print(f'wrote {path}', file=sys.stderr)
    return 0


def add_calibrate(sub: Any) -> None:
    """Add ``calibrate`` to the ``bag`` sub-commands."""
    p = sub.add_parser('calibrate', help='fit the twin (servo response, friction) to a run')
    p.add_argument('bag', help='bag directory with joint commands and joint states')
    p.add_argument('--out', default='params.yaml', help='twin params YAML to write')
    p.add_argument('--commands', default='/worm/joint_commands')
    p.add_argument('--states', default='/worm/joint_states')
    p.add_argument('--odom', default='/worm/odom',
                   help="the robot's own odometry (fits friction when present); '' for none")
    p.add_argument('--start', type=float,
                   help='window start [s after the first command] (default: 0.2 s before the '
                        'commands first move)')
    p.add_argument('--duration', type=float, default=4.0, help='window length [s]')
    p.add_argument('--rate', type=float, default=250.0, help='physics rate of the fit [Hz]')
    p.add_argument('--iterations', type=int, default=100, help='solver iterations of the fit')
    p.add_argument('--twin-rate', type=float,
                   help="the twin's physics rate [Hz] for the friction stage and the twin rows "
                        "(default: the twin node's)")
    p.add_argument('--twin-iterations', type=int, help="the twin's solver iterations")
    p.add_argument('--surface', default='wood',
                   help='ground mu to start from: a Table 6.2 preset or a number')
    p.add_argument('--no-friction', action='store_true', help='never fit friction')
    p.add_argument('--max-evaluations', type=int, default=80,
                   help='replays the least-squares stage may use')
    p.set_defaults(func=_calibrate)


def _calibrate(args: argparse.Namespace) -> int:
    from worm_analysis.calibrate import calibrate, FitOptions
    from worm_analysis.calibrate_data import load_calibration_data, WindowOptions
    from worm_analysis.calibrate_report import to_markdown, write_params
    from worm_analysis.calibrate_sim import ReplaySettings
    from worm_sim.config import TwinConfig

    window = WindowOptions(args.commands, args.states, args.odom, args.start, args.duration)
    try:
        surface: str | float = float(args.surface)
    except ValueError:
        surface = args.surface
    twin = TwinConfig()
    options = FitOptions(replay=ReplaySettings(args.rate, args.iterations),
                         twin=ReplaySettings(args.twin_rate or twin.physics_rate,
                                             args.twin_iterations or twin.solver_iterations),
                         surface=surface, fit_friction=not args.no_friction,
                         max_evaluations=args.max_evaluations)
    result = calibrate(load_calibration_data(args.bag, window), options)
    print(to_markdown(result), end='')
    if not result.success:
        print(f'worm bag calibrate: {args.out} not written: {result.reason}', file=sys.stderr)
        return 1
    print(f'wrote {write_params(result, args.out)}', file=sys.stderr)
    return 0
