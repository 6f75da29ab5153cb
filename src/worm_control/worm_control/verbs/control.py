"""``worm control compare``: the thesis' controller comparison (§6), torque and servo tables."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from worm_control.errors import ConfigError
from worm_control.experiment import CompareConfig, CompareResult, format_table, LAWS, run_compare


__all__ = ['register']


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``control`` with its ``compare`` sub-verb."""
    parser = subparsers.add_parser('control', help='controller studies (thesis ch. 5-6)')
    sub = parser.add_subparsers(dest='control_verb', metavar='ACTION')
    compare = sub.add_parser(
        'compare', help='PD, PID, FPID and SMC on the 5-link model (thesis §6, Fig. 6.7, 6.8)')
    compare.add_argument('--json', action='store_true', help='print the tables as JSON')
    compare.add_argument('--plots', metavar='DIR', help='write angle and velocity figures here')
    compare.add_argument('--duration', type=float, default=10.0, help='torque horizon [s]')
    compare.add_argument('--dt', type=float, default=1e-3, help='torque step [s]')
    compare.add_argument('--damping', type=float, default=0.5, help='viscous [N m s/rad]')
    compare.add_argument('--coriolis', action='store_true', help='include Coriolis terms')
    compare.add_argument('--no-gravity', action='store_true', help='drop gravity')
    compare.add_argument('--zoh', action='store_true',
                         help='hold the law output for dt (a digital controller at 1/dt)')
    compare.add_argument('--servo-duration', type=float, default=3.0, help='servo horizon [s]')
    compare.add_argument('--servo-dt', type=float, default=0.02, help='servo period [s]')
    compare.add_argument('--servo-lag', type=float, default=0.05,
                         help='servo time constant [s] (an assumption)')
    compare.add_argument('--laws', default=','.join(LAWS), help='comma-separated subset')
    compare.set_defaults(func=_compare)
    parser.set_defaults(func=lambda args: (parser.print_help(), 2)[1])


def _compare(args: argparse.Namespace) -> int:
    laws = tuple(k.strip() for k in args.laws.split(',') if k.strip())
    config = CompareConfig(
        duration=args.duration, dt=args.dt, damping=args.damping, coriolis=args.coriolis,
        gravity=not args.no_gravity, hold='zoh' if args.zoh else 'continuous',
        servo_duration=args.servo_duration, servo_dt=args.servo_dt, servo_lag=args.servo_lag,
        laws=laws)
    result = run_compare(config)
    if args.plots:
        _plots(result, Path(args.plots))
    if args.json:
        json.dump(result.as_dict(), sys.stdout, indent=2)
        print()
        return 0
    c = config
    print(format_table(result.torque_metrics,
                       f'Torque mode, thesis gains: {c.duration:g} s, dt {c.dt:g} s, '
                       f'damping {c.damping:g}, Coriolis {"on" if c.coriolis else "off"}, '
                       f'gravity {"on" if c.gravity else "off"}, law output {c.hold}; '
                       f'stall torque {c.robot.servo.stall_torque:.2f} N m', '[N m]'))
    print()
    print(format_table(result.servo_metrics,
                       f'Servo mode, hardware gains: {c.servo_duration:g} s every '
                       f'{c.servo_dt:g} s, lag {c.servo_lag:g} s, rate limit '
                       f'{c.robot.servo.max_speed:.2f} rad/s, 0.24 deg steps', '[rad]'))
    return 0


def _plots(result: object, folder: Path) -> None:
    from worm_control.plotting import plot_runs
    assert isinstance(result, CompareResult)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(f'cannot create plot folder {folder}: {err}') from err
    for runs, tag, title in ((result.torque_runs, 'torque', 'torque mode, thesis gains'),
                             (result.servo_runs, 'servo', 'servo mode, hardware gains')):
        if runs:
            plot_runs(runs, 'q', folder / f'control_{tag}_angles.png', title)
            plot_runs(runs, 'qd', folder / f'control_{tag}_velocities.png', title)
