"""
``worm doctor``: which runtime the nodes get here, its version and RMW, and why.

The same facts as ``worm --version``, with the reason a runtime was chosen and what to do for the
other one.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys

from worm_cli.errors import WormError


__all__ = ['register', 'version_line']


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm doctor``."""
    parser = sub.add_parser('doctor', help='the runtime, its version and RMW, and why')
    parser.add_argument('--json', action='store_true',
                        help='one JSON object: runtime, version, rmw, executor, chosen_by '
                             '(and fastdds_profile under rclpy)')
    parser.set_defaults(func=_doctor)


def version_line() -> str:
    """``worm 0.1.0 on rclpy 7.1.6 (rmw_fastrtps_cpp)``-style line for ``worm --version``."""
    from importlib import metadata

    from worm_common import ros
    info = ros.runtime_info()
    return (f'worm {metadata.version("worm_common")} on {info["runtime"]} {info["version"]} '
            f'({info["rmw"]})')


def _doctor(args: argparse.Namespace) -> int:
    try:
        from worm_common import ros
        info = ros.runtime_info()
    except WormError as err:
        print(f'runtime: none ({err})')
        return 1
    try:
        executor = ros.executor_name()
    except WormError as err:
        print(f'executor: none ({err})')
        return 1
    forced = os.environ.get('WORM_RUNTIME', '').strip().lower()
    if forced:
        chosen = f'WORM_RUNTIME={forced}'
    elif ros.BACKEND == 'rclpy':
        chosen = ('rclpy and the interfaces import (set WORM_RUNTIME=dds for the built-in '
                  'runtime)')
    else:
        chosen = str(ros.rclpy_missing())
    extra: dict[str, str] = {}
    if ros.BACKEND == 'rclpy':
        from worm_common.fastdds import describe
        extra['fastdds_profile'] = describe(os.environ)
    if args.json:
        print(json.dumps({**info, 'executor': executor, 'chosen_by': chosen, **extra}))
        return 0
    print(f'runtime: {info["runtime"]} {info["version"]}')
    print(f'rmw: {info["rmw"]}')
    print(f'executor: {executor}')
    print(f'python: {platform.python_version()} ({sys.executable}) on '
          f'{platform.system()} {platform.machine()}')
    print(f'chosen by: {chosen}')
    print(f'ROS_DOMAIN_ID: {os.environ.get("ROS_DOMAIN_ID", "0 (unset)")}')
    if 'fastdds_profile' in extra:
        print(f'Fast DDS profile: {extra["fastdds_profile"]}')
    return 0
