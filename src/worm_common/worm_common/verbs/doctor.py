"""
``worm doctor``: which runtime the nodes get here, its version and RMW, and why.

The same facts as ``worm --version``, with the reason a runtime was chosen and what to do for the
other one.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys

from worm_common.errors import WormError


__all__ = ['register', 'version_line']


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm doctor``."""
    parser = sub.add_parser('doctor', help='the runtime, its version and RMW, and why')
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
    forced = os.environ.get('WORM_RUNTIME', '').strip().lower()
    print(f'runtime: {info["runtime"]} {info["version"]}')
    print(f'rmw: {info["rmw"]}')
    print(f'python: {platform.python_version()} ({sys.executable}) on '
          f'{platform.system()} {platform.machine()}')
    if forced:
        print(f'chosen by: WORM_RUNTIME={forced}')
    elif ros.BACKEND == 'rclpy':
        print('chosen by: rclpy and the interfaces import (set WORM_RUNTIME=dds for the '
              'built-in runtime)')
    else:
        print(f'chosen by: {ros.rclpy_missing()}')
    print(f'ROS_DOMAIN_ID: {os.environ.get("ROS_DOMAIN_ID", "0 (unset)")}')
    return 0
