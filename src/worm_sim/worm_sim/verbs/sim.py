"""
``worm sim``: the robot's URDF and the thesis' simulation experiments.

``worm sim urdf [--out F]`` regenerates the URDF from ``worm_common.robot`` (default: the
checked-in ``src/worm_sim/urdf/worm.urdf``; ``--out -`` prints it).
"""

from __future__ import annotations

import argparse
import sys

from worm_sim.urdf import robot_urdf, source_urdf_path, write_urdf


__all__ = ['register']


def _urdf(args: argparse.Namespace) -> int:
    if args.out == '-':
        sys.stdout.write(robot_urdf())
        return 0
    path = write_urdf(args.out or source_urdf_path())
    print(f'wrote {path}')
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm sim`` and its sub-commands."""
    parser = subparsers.add_parser('sim', help='PyBullet twin: URDF and the thesis experiments')
    sub = parser.add_subparsers(dest='sim_command', metavar='COMMAND', required=True)
    urdf = sub.add_parser('urdf', help='regenerate the URDF from worm_common.robot')
    urdf.add_argument('--out', default=None,
                      help='output file (default: src/worm_sim/urdf/worm.urdf; - for stdout)')
    urdf.set_defaults(func=_urdf)
