"""
``worm param list | get | set | dump``: the ``ros2 param`` subset over a node's parameter services.

On the DDS backend this talks rmw_cyclonedds' service layout, so it reaches our nodes and ROS 2
nodes on Cyclone DDS. Under rclpy it hands over to ``ros2 param`` with the same arguments.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
from typing import Any

import yaml

from worm_common.errors import WormError


__all__ = ['register']


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm param``."""
    parser = sub.add_parser('param', help="list, get and set a node's parameters")
    verbs = parser.add_subparsers(dest='param_verb', metavar='SUBCOMMAND', required=True)
    for name, helptext in (('list', 'names of the parameters'),
                           ('dump', 'every parameter as a ROS 2 params file')):
        p = verbs.add_parser(name, help=helptext)
        p.add_argument('node', help='fully qualified node name, e.g. /worm/controller')
        p.set_defaults(func=_list if name == 'list' else _dump)
    p = verbs.add_parser('get', help='one parameter')
    p.add_argument('node')
    p.add_argument('name')
    p.set_defaults(func=_get)
    p = verbs.add_parser('set', help='set one parameter (the value is read as YAML)')
    p.add_argument('node')
    p.add_argument('name')
    p.add_argument('value')
    p.set_defaults(func=_set)
    for p in verbs.choices.values():
        p.add_argument('--timeout', type=float, default=10.0, help='seconds to wait for the node')


class _Remote:
    """Parameter-service clients of one remote node."""

    def __init__(self, node_name: str, timeout: float) -> None:
        from worm_common import ros
        if ros.BACKEND != 'dds':
            raise WormError('under rclpy use `ros2 param`; worm param serves the DDS backend')
        from worm_common.dds.context import get_default_context
        from worm_common.dds.service import Client
        from worm_common.names import validate_full_topic_name
        validate_full_topic_name(node_name)
        ros.init(args=[])
        self._ros = ros
        self._context = get_default_context()
        self._node = node_name
        self._timeout = timeout
        self._client_cls = Client
        self._clients: dict[str, Any] = {}

    def call(self, service: str, srv_type: str, **fields: Any) -> Any:
        client = self._clients.get(service)
        if client is None:
            client = self._client_cls(self._context, f'rcl_interfaces/srv/{srv_type}',
                                      f'{self._node}/{service}')
            self._clients[service] = client
        if not client.service_is_ready():
            print(f'waiting for node {self._node} (up to {self._timeout:g} s)', file=sys.stderr)
        if not client.wait_for_service(self._timeout):
            if not self._ros.ok():  # SIGINT/SIGTERM while waiting: a requested stop
                raise self._ros.ExternalShutdownException()
            raise WormError(f'node {self._node} not found: no {service} service within '
                            f'{self._timeout} s')
        return client.call(timeout_sec=self._timeout, **fields)

    def close(self) -> None:
        self._ros.try_shutdown()


def _value(msg: Any) -> Any:
    from worm_common.dds.parameter_service import parameter_from_msg
    from worm_common.dds.typesupport import message_class
    return parameter_from_msg(message_class('rcl_interfaces/msg/Parameter')(name='', value=msg))


def _ros2_param(args: argparse.Namespace) -> None:
    """Under rclpy, ``ros2 param`` does the same job: hand over to it."""
    from worm_common import ros
    if ros.BACKEND != 'rclpy' or shutil.which('ros2') is None:
        return
    # --no-daemon: discovery in this process's environment (a daemon keeps the one it started
    # with) and no ros2-daemon left running; we wait for the node with our own --timeout.
    argv = ['ros2', 'param', args.param_verb, '--no-daemon']
    if args.param_verb != 'list':  # ros2 param list has no --timeout (Jazzy)
        argv += ['--timeout', str(max(1, math.ceil(args.timeout)))]  # our wait for the node
    argv += ['--', args.node]  # values like -2.0 stay values
    argv += [getattr(args, k) for k in ('name', 'value') if getattr(args, k, None) is not None]
    os.execvp('ros2', argv)


def _with_remote(args: argparse.Namespace, body: Any) -> int:
    _ros2_param(args)
    remote = _Remote(args.node, args.timeout)
    try:
        return int(body(remote))
    finally:
        remote.close()


def _list(args: argparse.Namespace) -> int:
    def body(r: _Remote) -> int:
        for name in r.call('list_parameters', 'ListParameters').result.names:
            print(f'  {name}')
        return 0
    return _with_remote(args, body)


def _get(args: argparse.Namespace) -> int:
    def body(r: _Remote) -> int:
        param = _value(r.call('get_parameters', 'GetParameters', names=[args.name]).values[0])
        if param.type_.value == 0:
            print(f'Parameter not set: {args.name}')
            return 1
        print(f'{param.type_.name.replace("_", " ").title()} value is: {param.value}')
        return 0
    return _with_remote(args, body)


def _set(args: argparse.Namespace) -> int:
    from worm_common.dds.parameter import Parameter
    from worm_common.dds.parameter_service import value_to_msg
    from worm_common.dds.typesupport import message_class
    try:
        value = yaml.safe_load(args.value)
        param = Parameter(args.name, value=value)
    except (yaml.YAMLError, TypeError, ValueError) as err:
        raise WormError(f'cannot use {args.value!r} as a parameter value: {err}') from err
    msg = message_class('rcl_interfaces/msg/Parameter')(name=args.name,
                                                        value=value_to_msg(param))

    def body(r: _Remote) -> int:
        result = r.call('set_parameters', 'SetParameters', parameters=[msg]).results[0]
        if result.successful:
            print('Set parameter successful')
            return 0
        print(f'Setting parameter failed: {result.reason}')
        return 1
    return _with_remote(args, body)


def _dump(args: argparse.Namespace) -> int:
    def body(r: _Remote) -> int:
        names = list(r.call('list_parameters', 'ListParameters').result.names)
        values = r.call('get_parameters', 'GetParameters', names=names).values
        params = {n: _value(v).value for n, v in zip(names, values, strict=True)}
        print(yaml.safe_dump({args.node: {'ros__parameters': params}}, sort_keys=True), end='')
        return 0
    return _with_remote(args, body)

