"""``worm bag compare`` and ``worm bag calibrate``: added to worm_bag's ``bag`` verb."""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
import sys
from typing import Any

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.errors import CompareOptionError
from worm_analysis.report import to_dict, to_markdown


__all__ = ['add_calibrate', 'add_compare', 'output_folder_problem']


def _number(text: str, kind: type = float) -> Any:
    """``text`` as a finite ``kind`` (float or int), else a one-line usage error."""
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'{text} is not finite')
    return value


def _positive(kind: type) -> Any:
    """An argparse type: a finite ``kind`` > 0."""
    def parse(text: str) -> Any:
        value = _number(text, kind)
        if value <= 0:
            raise argparse.ArgumentTypeError(f'{text} must be > 0')
        return value
    parse.__name__ = f'positive {kind.__name__}'
    return parse


def _surface(text: str) -> str | float:
    """A Table 6.2 preset name or a friction coefficient >= 0."""
    from worm_description.errors import ParameterError
    from worm_description.robot import surface
    try:
        mu = float(text)
    except ValueError:
        try:
            surface(text)
        except ParameterError as err:
            raise argparse.ArgumentTypeError(str(err)) from None
        return text
    if not (math.isfinite(mu) and mu >= 0):
        raise argparse.ArgumentTypeError(f'friction coefficient {text} must be >= 0')
    return mu


def output_folder_problem(folder: str | Path) -> str:
    """'' if files can be written into ``folder`` (made if missing), else why not."""
    path = Path(folder)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        return f'cannot create {path}: {err.strerror or err}'
    if not path.is_dir():
        return f'{path} is not a folder'
    if not os.access(path, os.W_OK | os.X_OK):
        return f'{path} is not writable'
    return ''


def add_compare(sub: Any) -> None:
    """Add ``compare`` to the ``bag`` sub-commands."""
    p = sub.add_parser('compare', help='compare joint states, displacement and tracking')
    p.add_argument('bag', help='bag directory')
    p.add_argument('bag2', nargs='?', help='second run: compare the same topic in both')
    p.add_argument('--a', dest='topic_a', metavar='TOPIC',
                   help='the reference joint states (default /worm/joint_states, the hardware)')
    p.add_argument('--b', dest='topic_b', metavar='TOPIC',
                   help='the joint states compared with it (default /worm/twin/joint_states, '
                        'the twin, or --a with BAG2)')
    p.add_argument('--odom', default='/worm/odom', metavar='TOPIC',
                   help="the robot's own odometry: the hardware's displacement")
    p.add_argument('--odom-twin', default='/worm/twin/odom', metavar='TOPIC',
                   help="the twin's odometry: the twin's displacement")
    p.add_argument('--gait-status', default='/worm/gait/status')
    p.add_argument('--controller-state', default='/worm/controller/state')
    p.add_argument('--max-lag', type=_positive(float), default=1.0,
                   help='lag search range ± [s], > 0')
    p.add_argument('--json', action='store_true', help='print JSON instead of Markdown')
    p.add_argument('--plots', metavar='DIR', help='write PNG figures into DIR')
    p.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    if args.plots and (problem := output_folder_problem(args.plots)):
        print(f'worm bag compare: --plots: {problem}', file=sys.stderr)
        return 2
    try:
        options = CompareOptions(topic_a=args.topic_a, topic_b=args.topic_b, odom=args.odom,
                                 odom_twin=args.odom_twin, gait_status=args.gait_status,
                                 controller_state=args.controller_state, max_lag=args.max_lag)
    except CompareOptionError as err:
        print(f'worm bag compare: {err}', file=sys.stderr)
        return 2
    report = build_report(args.bag, args.bag2, options)
    if args.json:
        print(json.dumps(to_dict(report), indent=2))
    else:
        print(to_markdown(report), end='')
    if args.plots:
        from worm_analysis.plots import write_plots

        try:
            written = write_plots(report, args.plots)
        except OSError as err:
            print(f'worm bag compare: writing the plots into {args.plots} failed: {err}',
                  file=sys.stderr)
            return 1
        for path in written:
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
    p.add_argument('--start', type=_number,
                   help='window start [s after the first command] (default: 0.2 s before the '
                        'commands first move)')
    p.add_argument('--duration', type=_positive(float), default=4.0, help='window length [s]')
    p.add_argument('--rate', type=_positive(float), default=250.0,
                   help='physics rate of the fit [Hz]')
    p.add_argument('--iterations', type=_positive(int), default=100,
                   help='solver iterations of the fit')
    p.add_argument('--twin-rate', type=_positive(float),
                   help="the twin's physics rate [Hz] for the friction stage and the twin rows "
                        "(default: the twin node's)")
    p.add_argument('--twin-iterations', type=_positive(int), help="the twin's solver iterations")
    p.add_argument('--surface', type=_surface, default='wood',
                   help='ground mu to start from: a Table 6.2 preset or a number')
    p.add_argument('--no-friction', action='store_true', help='never fit friction')
    p.add_argument('--max-evaluations', type=_positive(int), default=80,
                   help='replays the least-squares stage may use')
    p.set_defaults(func=_calibrate)


def _calibrate(args: argparse.Namespace) -> int:
    from worm_analysis.calibrate import calibrate, FitOptions
    from worm_analysis.calibrate_data import load_calibration_data, WindowOptions
    from worm_analysis.calibrate_report import to_markdown, write_params
    from worm_analysis.calibrate_sim import ReplaySettings
    from worm_sim.config import TwinConfig

    out = Path(args.out)
    if (problem := output_folder_problem(out.parent)) or out.is_dir():
        print(f'worm bag calibrate: --out {out}: {problem or "is a folder"}', file=sys.stderr)
        return 2
    window = WindowOptions(args.commands, args.states, args.odom, args.start, args.duration)
    surface: str | float = args.surface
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
