"""
``worm view``: the view node alone against a running graph, or its layout written for import.

``worm view [--host H] [--port P] [--namespace NS] [--topics T ...] [--allow-publish T ...]``
starts the node (as ``ros2 run worm_view view`` with those parameters) and prints the ws://
address and the Foxglove link; Ctrl-C stops it. A port in use is one line naming it, exit 1.
``worm view --layout PATH`` writes the shipped layout (for ``--namespace``) and exits.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from worm_view.config import ViewConfig


__all__ = ['register', 'ros_arguments']


def ros_arguments(args: argparse.Namespace) -> list[str]:
    """The ``--ros-args`` that give the node the options of ``args``."""
    params = {'host': args.host, 'port': args.port, 'namespace': args.namespace}
    if args.topics:
        params['topics'] = '[' + ','.join(args.topics) + ']'
    if args.allow_publish is not None:
        params['allow_publish'] = '[' + ','.join(args.allow_publish) + ']'
    out = ['--ros-args']
    for name, value in params.items():
        out += ['-p', f'{name}:={value}']
    return out


def _view(args: argparse.Namespace) -> int:
    if args.layout:
        from worm_view.errors import LayoutError
        from worm_view.layout import write_layout
        try:
            path = write_layout(args.layout, args.namespace)
        except LayoutError as err:
            print(f'worm view: {err}', file=sys.stderr)
            return 1
        print(f'wrote {path}: in Foxglove, Layouts → Import from file')
        return 0
    from worm_common.node_main import spin_node
    from worm_view.errors import ViewStartError
    from worm_view.view_node import ViewNode

    def make() -> ViewNode:
        node = ViewNode()
        print(f'worm view: {node.server.url}\nFoxglove: {node.server.app_url()}', flush=True)
        return node
    return spin_node(make, ['worm-view', *ros_arguments(args)], refused=(ViewStartError,))


def register(subparsers: Any) -> None:
    """Add ``view`` to the ``worm`` parser."""
    d = ViewConfig()
    p = subparsers.add_parser('view', help='serve the robot and its twin to Foxglove '
                              '(WebSocket), or write its layout')
    p.add_argument('--host', default=d.host, help=f'address to bind (default {d.host})')
    p.add_argument('--port', type=int, default=d.port, help=f'port (default {d.port}; 0: any)')
    p.add_argument('--namespace', default=d.namespace,
                   help=f'namespace of the relative topics (default {d.namespace})')
    p.add_argument('--topics', nargs='+', metavar='TOPIC',
                   help="topics to serve (default: the robot's thirteen, docs/view.md)")
    p.add_argument('--allow-publish', nargs='*', metavar='TOPIC',
                   help=f'topics a client may publish to (default {" ".join(d.allow_publish)}; '
                   'none: nothing)')
    p.add_argument('--layout', metavar='PATH', help='write the Foxglove layout to PATH and exit')
    p.set_defaults(func=_view)
