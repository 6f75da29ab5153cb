"""
``worm param list | get | set | dump``: the ``ros2 param`` subset over a node's parameter services.

It runs on the active runtime, so it needs no ``ros2`` command (PyPI's rclpy has none): under
rclpy its clients are rclpy's and reach any node of the same RMW; on the DDS backend they talk
rmw_cyclonedds' service layout, so they reach our nodes and ROS 2 nodes on Cyclone DDS. The
output is ``ros2 param``'s.

Services do not cross DDS vendors (Fast DDS carries a request's id out of band, Cyclone in the
payload), topics do. So before calling, it reads the vendor of the node's participant from the
graph (the first two bytes of an endpoint's GID, RTPS's vendor id: 01.0f Fast DDS, 01.10
Cyclone DDS) and, where it is the other one, runs itself again on the runtime that speaks it
(``WORM_RUNTIME=dds`` for a node on Cyclone DDS seen from rclpy on Fast DDS, ``rclpy`` the other
way), saying so on stderr.

A node is named fully qualified (``/worm/twin``) or relative to the root (``twin``), checked as a
node name (``worm_cli.node_names``). Before calling, it waits for the node to be in the graph:
without ``--timeout`` for the discovery wait only, so a node that is not running is "not found"
within seconds, with the nodes there are, the closest names first.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
from typing import Any

import yaml

from worm_cli.errors import WormError
from worm_cli.graph_hints import closest_first, HINT_AFTER_S, WaitHint
from worm_cli.graph_wait import wait_on_graph
from worm_cli.node_names import absolute_node_name, graph_node_names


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
        p.add_argument(
            '--timeout', type=float, default=None,
            help='seconds to wait for the node to appear, then for each answer (default: '
                 f'the discovery wait, {DISCOVERY_S["dds"]:g} s on the built-in runtime and '
                 f'{DISCOVERY_S["rclpy"]:g} s on rclpy, then "not found" with the nodes '
                 f'there are; a node in the graph gets {SERVICE_TIMEOUT_S:g} s to answer)')


#: How long a node that is running takes to show in the graph [s], by runtime: Cyclone DDS on
#: loopback within a second; Fast DDS (rclpy's) showed a running node after up to 2.9 s (the
#: wait of ``worm topic list``).
DISCOVERY_S = {'dds': 5.0, 'rclpy': 5.0}
#: How long a node in the graph has to offer its parameter services and answer [s].
SERVICE_TIMEOUT_S = 10.0
#: Longest sleep of the discovery wait on the built-in runtime, whose graph events do not
#: include a node's announcement (``ros_discovery_info``), only its endpoints [s]. At 0.25 s
#: these looks took 1.25 % of a core in a loaded CI run (tests/test_waiting_verbs.py: < 1 %).
_DISCOVERY_POLL_S = 0.5
#: How many nodes a "not found" names at most.
_NODES_SHOWN = 12

#: RTPS vendor ids (the first two bytes of a GUID prefix) of the two vendors we meet.
_FAST_DDS, _CYCLONE_DDS = b'\x01\x0f', b'\x01\x10'
_VENDOR_NAMES = {_FAST_DDS: 'Fast DDS', _CYCLONE_DDS: 'Cyclone DDS'}
_VENDOR_OF_RMW = {'rmw_fastrtps_cpp': _FAST_DDS, 'rmw_cyclonedds_cpp': _CYCLONE_DDS}
#: The runtime whose default middleware speaks each vendor's service layout.
_RUNTIME_OF_VENDOR = {_FAST_DDS: 'rclpy', _CYCLONE_DDS: 'dds'}


def _own_node_name() -> str:
    """The name of our graph node: hidden (a leading ``_``), as ros2cli's own nodes are."""
    return f'_worm_param_{os.getpid()}'


class _OtherVendor(Exception):
    """The node's participant is of another DDS vendor: run on ``runtime`` instead."""

    def __init__(self, vendor: str, runtime: str) -> None:
        super().__init__(vendor, runtime)
        self.vendor, self.runtime = vendor, runtime


class _Remote:
    """Parameter-service clients of one remote node, on the active runtime."""

    def __init__(self, node_name: str, timeout: float | None) -> None:
        self._node = absolute_node_name(node_name)  # before any ROS: a usage error
        from worm_common import ros
        ros.init(args=[])
        self._ros = ros
        #: The user's --timeout: the node's appearance, then each answer, waits this long.
        self._timeout = timeout
        self._clients: dict[str, Any] = {}
        self._local: Any = None
        self._graph: Any = None
        self._checked = False
        self._seen = False
        if ros.BACKEND == 'rclpy':
            import rclpy
            self._local = rclpy.create_node(
                _own_node_name(), start_parameter_services=False, enable_rosout=False)
        else:
            from worm_dds.context import get_default_context
            self._context = get_default_context()

    @property
    def node(self) -> str:
        """The fully qualified name of the node asked."""
        return self._node

    def _client(self, service: str, srv_type: str) -> Any:
        client = self._clients.get(service)
        if client is None:
            name = f'{self._node}/{service}'
            if self._ros.BACKEND == 'rclpy':
                cls = getattr(importlib.import_module('rcl_interfaces.srv'), srv_type)
                client = self._local.create_client(cls, name)
            else:
                from worm_dds.service import Client
                client = Client(self._context, f'rcl_interfaces/srv/{srv_type}', name)
            self._clients[service] = client
        return client

    def _own_vendor(self) -> bytes | None:
        if self._ros.BACKEND == 'dds':
            return _CYCLONE_DDS
        return _VENDOR_OF_RMW.get(self._ros.runtime_info()['rmw'])

    def _check_vendor(self, service: str) -> None:
        """_OtherVendor if the node's participant speaks another vendor's service layout."""
        graph = self._local if self._ros.BACKEND == 'rclpy' else self._graph_node()
        # The service's request reader, which wait_for_service has just seen.
        request_topic = f'rq{self._node}/{service}Request'
        gids = [bytes(info.endpoint_gid[:2]) for info in
                graph.get_subscriptions_info_by_topic(request_topic, no_mangle=True)]
        own = self._own_vendor()
        if not gids or own is None or gids[0] == own:
            return
        vendor = _VENDOR_NAMES.get(gids[0], f'vendor {gids[0].hex(".")}')
        runtime = _RUNTIME_OF_VENDOR.get(gids[0])
        if runtime is not None and runtime != self._ros.BACKEND:
            raise _OtherVendor(vendor, runtime)
        raise WormError(f'node {self._node} runs on {vendor}, whose services this runtime '
                        'cannot call')

    def _graph_node(self) -> Any:
        if self._graph is None:
            self._graph = self._ros.Node(_own_node_name(), start_parameter_services=False)
        return self._graph

    def _graph_view(self) -> Any:
        """A node of ours to read the graph with."""
        return self._local if self._ros.BACKEND == 'rclpy' else self._graph_node()

    def _nodes(self) -> list[str]:
        return graph_node_names(self._graph_view())

    def _await_node(self, client: Any) -> None:
        """
        Return once the node is in the graph (or its service is there), else WormError.

        Without --timeout the wait is the discovery wait: a node that is not in the graph by
        then is not running, and the error names the nodes that are, the closest first.
        """
        if self._seen:
            return

        def present() -> bool:
            return self._node in self._nodes()
        wait = DISCOVERY_S[self._ros.BACKEND] if self._timeout is None else self._timeout
        if not (client.service_is_ready() or present()):
            print(f'waiting for node {self._node} (up to {wait:g} s)', file=sys.stderr,
                  flush=True)
            # The discovery wait ends in an error that names the nodes: no hint before it.
            hint = WaitHint(f'node {self._node} is not in the graph yet', self._node, present,
                            self._nodes, kind='nodes',
                            after=HINT_AFTER_S if self._timeout is not None else math.inf)
            # The built-in runtime wakes on the client's matching and on discovery, and
            # looks every _DISCOVERY_POLL_S for the discovery wait: a node's announcement
            # (ros_discovery_info) is no discovery event. rclpy polls (graph_wait).
            entities = [e for e in (getattr(client, '_writer', None),
                                    getattr(client, '_reader', None)) if e is not None]
            if not wait_on_graph(self._ros, lambda: client.service_is_ready() or present(),
                                 wait, node=self._graph_view(), entities=entities, hint=hint,
                                 poll_s=_DISCOVERY_POLL_S, poll_for=DISCOVERY_S['dds']):
                raise WormError(self._not_found(wait))
        self._seen = True

    def _not_found(self, waited: float) -> str:
        nodes = closest_first(self._node, self._nodes())
        if not nodes:
            there = 'no node is in the graph'
        else:
            more = len(nodes) - _NODES_SHOWN
            there = ('nodes in the graph, closest first: ' + ', '.join(nodes[:_NODES_SHOWN])
                     + (f' and {more} more' if more > 0 else ''))
        return f'node {self._node} not found (not in the graph after {waited:g} s); {there}'

    def call(self, service: str, srv_type: str, **fields: Any) -> Any:
        client = self._client(service, srv_type)
        self._await_node(client)
        timeout = SERVICE_TIMEOUT_S if self._timeout is None else self._timeout
        if not client.service_is_ready():
            print(f'waiting for the {service} service of node {self._node} (up to {timeout:g} '
                  's)', file=sys.stderr, flush=True)
        if not client.wait_for_service(timeout):
            if not self._ros.ok():  # SIGINT/SIGTERM while waiting: a requested stop
                raise self._ros.ExternalShutdownException()
            raise WormError(f'node {self._node} is in the graph but offers no {service} '
                            f'service (waited {timeout:g} s)')
        if not self._checked:
            self._checked = True
            self._check_vendor(service)
        if self._ros.BACKEND != 'rclpy':
            try:
                return client.call(timeout_sec=timeout, **fields)
            except TimeoutError as err:
                raise WormError(f'node {self._node}: no {service} reply within '
                                f'{timeout:g} s') from err
        future = client.call_async(client.srv_type.Request(**fields))
        self._ros.spin_until_future_complete(self._local, future, timeout_sec=timeout)
        if not future.done():
            if not self._ros.ok():
                raise self._ros.ExternalShutdownException()
            raise WormError(f'node {self._node}: no {service} reply within {timeout:g} s')
        return future.result()

    def value(self, msg: Any) -> tuple[int, Any]:
        """(type, value) of an rcl_interfaces/ParameterValue."""
        if self._ros.BACKEND == 'rclpy':
            from rclpy.parameter import parameter_value_to_python
            value = parameter_value_to_python(msg)
            return int(msg.type), list(value) if hasattr(value, 'tolist') else value
        from worm_dds.parameter_service import parameter_from_msg
        from worm_dds.typesupport import message_class
        param = parameter_from_msg(message_class('rcl_interfaces/msg/Parameter')(name='',
                                                                                 value=msg))
        return param.type_.value, param.value

    def parameter_msg(self, name: str, value: Any) -> Any:
        """rcl_interfaces/Parameter ``name`` = ``value``; ValueError/TypeError if it is none."""
        param = self._ros.Parameter(name, value=value)
        if self._ros.BACKEND == 'rclpy':
            rclpy_param: Any = param    # rclpy.parameter.Parameter (mypy reads the backend's)
            return rclpy_param.to_parameter_msg()
        from worm_dds.parameter_service import value_to_msg
        from worm_dds.typesupport import message_class
        return message_class('rcl_interfaces/msg/Parameter')(name=name, value=value_to_msg(param))

    def close(self) -> None:
        if self._ros.BACKEND == 'rclpy':
            self._local.destroy_node()
        if self._graph is not None:
            self._graph.destroy_node()
        self._ros.try_shutdown()


#: rcl_interfaces/ParameterType, as ``ros2 param get`` names it.
_TYPE_NAMES = {1: 'Boolean value is', 2: 'Integer value is', 3: 'Double value is',
               4: 'String value is', 5: 'Byte values are', 6: 'Boolean values are',
               7: 'Integer values are', 8: 'Double values are', 9: 'String values are'}


def _with_remote(args: argparse.Namespace, body: Any) -> int:
    remote = _Remote(args.node, args.timeout)
    try:
        return int(body(remote))
    except _OtherVendor as other:
        hand_over = other
    finally:
        remote.close()
    return _run_on(hand_over.runtime, hand_over.vendor, remote.node)


def _run_on(runtime: str, vendor: str, node: str) -> int:
    """This ``worm param`` command again, on ``runtime``; its exit status."""
    import subprocess
    if os.environ.get('WORM_PARAM_HANDED_OVER'):
        raise WormError(f'node {node} runs on {vendor}, and so does not answer this runtime')
    print(f'node {node} runs on {vendor}: asking it on the {runtime} runtime',
          file=sys.stderr)
    env = dict(os.environ, WORM_RUNTIME=runtime, WORM_PARAM_HANDED_OVER='1')
    argv = [sys.executable, '-m', 'worm_cli', *sys.argv[1:]]
    return subprocess.run(argv, env=env, check=False).returncode


def _list(args: argparse.Namespace) -> int:
    def body(r: _Remote) -> int:
        for name in r.call('list_parameters', 'ListParameters').result.names:
            print(f'  {name}')
        return 0
    return _with_remote(args, body)


def _get(args: argparse.Namespace) -> int:
    def body(r: _Remote) -> int:
        kind, value = r.value(
            r.call('get_parameters', 'GetParameters', names=[args.name]).values[0])
        if kind not in _TYPE_NAMES:
            print(f'Parameter not set: {args.name}')
            return 1
        print(f'{_TYPE_NAMES[kind]}: {value}')
        return 0
    return _with_remote(args, body)


def _set(args: argparse.Namespace) -> int:
    try:
        value = yaml.safe_load(args.value)
    except yaml.YAMLError as err:
        raise WormError(f'cannot use {args.value!r} as a parameter value: {err}') from err

    def body(r: _Remote) -> int:
        try:
            msg = r.parameter_msg(args.name, value)
        except (TypeError, ValueError) as err:
            raise WormError(f'cannot use {args.value!r} as a parameter value: {err}') from err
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
        params = {n: r.value(v)[1] for n, v in zip(names, values, strict=True)}
        print(yaml.safe_dump({r.node: {'ros__parameters': params}}, sort_keys=True), end='')
        return 0
    return _with_remote(args, body)

