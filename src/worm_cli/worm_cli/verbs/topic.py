"""
``worm topic list | info | echo | pub | hz``: the ``ros2 topic`` subset, on the active runtime.

Works against our nodes and real ROS 2 nodes alike: topics and types come from DDS discovery (or
rclpy's graph), and echo picks a QoS compatible with the topic's publishers as ros2cli does.
A wait for a topic the graph does not have (echo, hz, pub --once) names the similar topics it
has after a few seconds, once, on stderr, and goes on waiting (``worm_cli.graph_hints``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Any, Callable, Sequence

import yaml

from worm_cli.errors import WormError
from worm_cli.graph_hints import similar_names, WaitHint
from worm_cli.graph_wait import wait_on_graph
from worm_common.errors import InterfaceError


#: Default wait of ``topic list`` on rclpy: Fast DDS (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
#: 2 cores) showed a node that was already running 0 to 2.9 s after the lister started.
FASTDDS_DISCOVERY_S = 3.0

__all__ = ['register']


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm topic``."""
    parser = sub.add_parser('topic', help='list, echo, publish and measure topics')
    verbs = parser.add_subparsers(dest='topic_verb', metavar='SUBCOMMAND', required=True)
    p = verbs.add_parser('list', help='topics in the graph')
    p.add_argument('-t', '--show-types', action='store_true', help="print each topic's type")
    p.add_argument('--wait', type=float, default=None,
                   help='seconds to wait for discovery (default: 0.5 on the built-in runtime, '
                        f'{FASTDDS_DISCOVERY_S:g} on rclpy, whose Fast DDS took up to 2.9 s to '
                        'show a running node)')
    p.set_defaults(func=_list)
    p = verbs.add_parser('info', help="a topic's type, publishers and subscriptions")
    p.add_argument('topic')
    p.add_argument('-v', '--verbose', action='store_true',
                   help='each endpoint as ros2 topic info -v prints it (type hash, GID, QoS)')
    p.add_argument('--wait', type=float, default=None,
                   help='seconds to wait for discovery (as topic list)')
    p.set_defaults(func=_info)
    p = verbs.add_parser('echo', help='print messages of a topic')
    p.add_argument('topic')
    p.add_argument('type', nargs='?', help='message type (default: learned from discovery)')
    p.add_argument('--once', action='store_true', help='print one message and exit')
    p.add_argument('--json', action='store_true', help='one JSON object per line')
    p.add_argument('--timeout', type=float, default=None,
                   help='give up (exit 1) if nothing arrives in this many seconds')
    p.set_defaults(func=_echo)
    p = verbs.add_parser('pub', help='publish a message given as YAML')
    p.add_argument('topic')
    p.add_argument('type', help='message type, e.g. sensor_msgs/msg/JointState')
    p.add_argument('values', nargs='?', default='{}', help='fields as YAML, e.g. "{name: [a]}"')
    p.add_argument('-r', '--rate', type=float, default=1.0, help='publishing rate [Hz]')
    p.add_argument('-1', '--once', action='store_true', help='publish once and exit')
    p.add_argument('-t', '--times', type=int, default=0, help='publish N times and exit')
    p.add_argument('--transient-local', action='store_true',
                   help='latch: reliable, transient local, depth 1')
    p.add_argument('--max-wait-time-secs', type=float, default=10.0,
                   help='with --once/--times: wait this long for a subscriber')
    p.set_defaults(func=_pub)
    p = verbs.add_parser('hz', help='measure the publishing rate of a topic')
    p.add_argument('topic')
    p.add_argument('--window', type=int, default=10000, help='samples in the moving window')
    p.add_argument('--count', type=int, default=0, help='stop after N reports')
    p.set_defaults(func=_hz)


class _Session:
    """A hidden node on the active runtime, shut down on exit."""

    def __enter__(self) -> Any:
        from worm_common import ros
        self.ros = ros
        ros.init(args=[])
        self.node = ros.Node(f'_worm_topic_{os.getpid()}')
        return self

    def __exit__(self, *exc: object) -> None:
        self.node.destroy_node()
        self.ros.try_shutdown()

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while self.ros.ok() and (left := end - time.monotonic()) > 0:
            self.ros.spin_once(self.node, timeout_sec=left)

    def discovery_wait(self, wait: float | None) -> float:
        """``wait``, or the runtime's default discovery wait of ``topic list`` and ``info``."""
        if wait is not None:
            return wait
        return 0.5 if self.ros.BACKEND == 'dds' else FASTDDS_DISCOVERY_S

    def topic_names(self) -> list[str]:
        """The topics in the graph."""
        return [name for name, _types in self.node.get_topic_names_and_types()]

    def hint(self, topic: str, kind: str = 'publisher') -> WaitHint:
        """The hint of a wait for a ``kind`` ('publisher' or 'subscriber') of ``topic``."""
        count = (self.node.count_publishers if kind == 'publisher'
                 else self.node.count_subscribers)
        return WaitHint(f'no {kind} of {topic} yet', topic, lambda: count(topic) > 0,
                        self.topic_names)

    def wait_until(self, ready: Callable[[], bool], timeout: float | None,
                   entities: Sequence[Any] = (), hint: WaitHint | None = None) -> bool:
        """
        Sleep until ``ready()`` (True), the timeout (False) or SIGINT/SIGTERM (raises).

        On the DDS backend the wait is event-driven (discovery and matching wake it); under
        rclpy it spins the node in 0.1 s slices, as rclpy's own waits poll. A ``hint`` is
        looked at with ``ready``, and the wait wakes when it is first due (``graph_wait``).
        """
        return wait_on_graph(self.ros, ready, timeout, node=self.node, entities=entities,
                             hint=hint)

    def wait_for_type(self, topic: str, timeout: float | None, hint: WaitHint) -> str:
        """The type of ``topic``, once the graph has it (ros2cli's ``get_msg_class``)."""
        fq = self.node.resolve_topic_name(topic)
        found: list[str] = []

        def ready() -> bool:
            found.extend(str(types[0]) for name, types in self.node.get_topic_names_and_types()
                         if name == fq and types)
            return bool(found)
        if not ready():
            print(f'WARNING: topic [{fq}] does not appear to be published yet', file=sys.stderr,
                  flush=True)
            if not self.wait_until(ready, timeout, hint=hint):
                raise WormError(f'topic {fq} has no publisher (waited {timeout} s)')
        return found[0]


def _list(args: argparse.Namespace) -> int:
    with _Session() as s:
        s.spin_for(s.discovery_wait(args.wait))
        for name, types in s.node.get_topic_names_and_types():
            print(f'{name} [{", ".join(types)}]' if args.show_types else name)
    return 0


def _fq_node(info: Any) -> str:
    """The fully qualified name of an endpoint's node (rmw's placeholder if not announced)."""
    from worm_dds.names import fully_qualified_node_name
    name, namespace = str(info.node_name), str(info.node_namespace)
    if name.startswith('_NODE_NAME_UNKNOWN') or not namespace.startswith('/'):
        return name
    return fully_qualified_node_name(namespace, name)


def endpoint_line(info: Any) -> str:
    """
    One endpoint (an rclpy TopicEndpointInfo) on one line: node, type, QoS.

    For example ``/worm/talker [sensor_msgs/msg/JointState] RELIABLE, VOLATILE, KEEP_LAST (10)``.
    """
    qos = info.qos_profile
    policies = [qos.reliability.name, qos.durability.name]
    if qos.history.name == 'KEEP_LAST':
        policies.append(f'KEEP_LAST ({qos.depth})')
    elif qos.history.name != 'UNKNOWN':  # a remote endpoint's history is not on the wire
        policies.append(qos.history.name)
    return f'{_fq_node(info)} [{info.topic_type}] {", ".join(policies)}'


def participants_note(infos: Sequence[Any], kind: str) -> str | None:
    """
    A note when one node name has endpoints in more than one participant (process), or None.

    Two systems started in the same domain (two launches, a robot and its twin) both publish
    under the same node names: the GIDs' participant prefixes (12 bytes) tell them apart.
    """
    by_node: dict[str, set[bytes]] = {}
    for info in infos:
        by_node.setdefault(_fq_node(info), set()).add(bytes(info.endpoint_gid[:12]))
    twice = sorted(node for node, prefixes in by_node.items() if len(prefixes) > 1)
    if not twice:
        return None
    counts = ', '.join(f'{node} in {len(by_node[node])}' for node in twice)
    return (f'note: {kind} of the same node name in more than one participant ({counts}): '
            'more than one system runs in this domain?')


def _info(args: argparse.Namespace) -> int:
    """``ros2 topic info [-v]``, each endpoint on a line of its own without ``-v``."""
    with _Session() as s:
        topic = s.node.resolve_topic_name(args.topic)
        s.spin_for(s.discovery_wait(args.wait))
        names_and_types = dict(s.node.get_topic_names_and_types())
        if topic not in names_and_types:
            similar = similar_names(topic, names_and_types)
            hint = f'; similar topics: {", ".join(similar)}' if similar else ''
            raise WormError(f"Unknown topic '{topic}'{hint}")
        types = names_and_types[topic]
        end = '\n\n' if args.verbose else '\n'
        print(f'Type: {types[0] if len(types) == 1 else types}', end=end)
        for label, kind, infos in (
                ('Publisher', 'publishers', s.node.get_publishers_info_by_topic(topic)),
                ('Subscription', 'subscriptions',
                 s.node.get_subscriptions_info_by_topic(topic))):
            print(f'{label} count: {len(infos)}', end=end)
            for info in infos:
                if args.verbose:
                    print(info, end=end)
                else:
                    print(f'  {endpoint_line(info)}')
            if (note := participants_note(infos, kind)) is not None:
                print(note, end=end)
    return 0


def _echo_qos(s: _Session, topic: str) -> Any:
    """Reliable/transient-local only if every publisher offers it (ros2cli's choice)."""
    ros = s.ros
    infos = s.node.get_publishers_info_by_topic(topic)
    reliable = all(i.qos_profile.reliability == ros.ReliabilityPolicy.RELIABLE for i in infos)
    latched = bool(infos) and all(
        i.qos_profile.durability == ros.DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return ros.QoSProfile(
        depth=10,
        reliability=ros.ReliabilityPolicy.RELIABLE if reliable else
        ros.ReliabilityPolicy.BEST_EFFORT,
        durability=ros.DurabilityPolicy.TRANSIENT_LOCAL if latched else
        ros.DurabilityPolicy.VOLATILE)


def _echo(args: argparse.Namespace) -> int:
    from worm_common import messages
    from worm_dds.msgdict import to_dict
    with _Session() as s:
        topic = s.node.resolve_topic_name(args.topic)
        hint = s.hint(topic)  # of the wait for the type, then of the wait for messages
        type_name = args.type or s.wait_for_type(topic, args.timeout, hint)
        cls = messages.get(type_name)
        received: list[Any] = []

        def show(msg: Any) -> None:
            data = to_dict(msg)
            if args.json:
                print(json.dumps(data, default=str), flush=True)
            else:
                print(yaml.safe_dump(data, sort_keys=False, default_flow_style=None).rstrip())
                print('---', flush=True)
            received.append(1)

        s.node.create_subscription(cls, topic, show, _echo_qos(s, topic))
        end = None if args.timeout is None else time.monotonic() + args.timeout
        while s.ros.ok() and not (args.once and received):
            if end is not None and time.monotonic() > end:
                print(f'no message on {topic} in {args.timeout} s', file=sys.stderr)
                return 1
            if not received:
                hint.poll()
            s.ros.spin_once(s.node, timeout_sec=0.5)
    return 0


def _build(type_name: str, values: str) -> Any:
    from worm_common import messages
    from worm_dds.msgdict import from_dict
    try:
        data = yaml.safe_load(values)
    except yaml.YAMLError as err:
        raise InterfaceError(f'values are not valid YAML: {values!r}: {err}') from err
    cls = messages.get(type_name)
    msg = from_dict(cls, data)
    if hasattr(msg, 'serialize'):
        try:
            msg.serialize()
        except Exception as err:  # the DDS type support says which field is wrong
            raise InterfaceError(f'values do not fit {type_name}: {err}') from err
    return cls, msg


def _pub(args: argparse.Namespace) -> int:
    cls, msg = _build(args.type, args.values)
    times = 1 if args.once else args.times
    if not args.rate > 0 or not math.isfinite(args.rate):
        raise WormError(f'--rate {args.rate} must be a positive number of Hz')
    with _Session() as s:
        ros = s.ros
        qos = (ros.QoSProfile(depth=1, durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
               if args.transient_local else ros.QoSProfile(depth=10))
        pub = s.node.create_publisher(cls, args.topic, qos)
        if times and pub.get_subscription_count() < 1:
            print('Waiting for at least 1 matching subscription(s)...', flush=True)
            writer = getattr(pub, '_writer', None)  # the DDS backend: its matching wakes us
            s.wait_until(lambda: pub.get_subscription_count() > 0, args.max_wait_time_secs,
                         () if writer is None else (writer,),
                         hint=s.hint(pub.topic_name, 'subscriber'))
        count = 0
        print(f'publisher: beginning loop on {pub.topic_name}', flush=True)
        while ros.ok():
            pub.publish(msg)
            count += 1
            print(f'publishing #{count}: {msg}', flush=True)
            if times and count >= times:
                pub.wait_for_all_acked(ros.Duration(seconds=2))
                break
            s.spin_for(1.0 / args.rate)
    return 0


def _hz(args: argparse.Namespace) -> int:
    with _Session() as s:
        topic = s.node.resolve_topic_name(args.topic)
        from worm_common import messages
        hint = s.hint(topic)
        cls = messages.get(s.wait_for_type(topic, None, hint))
        stamps: list[float] = []
        s.node.create_subscription(cls, topic, lambda _m: stamps.append(time.monotonic()),
                                   _echo_qos(s, topic), raw=True)
        reports = 0
        while s.ros.ok() and (not args.count or reports < args.count):
            s.spin_for(1.0)
            window = stamps[-args.window:]
            if len(window) < 2:
                print('no new messages', flush=True)
                if not stamps:
                    hint.poll()
                continue
            gaps = [b - a for a, b in zip(window, window[1:], strict=False)]
            mean = sum(gaps) / len(gaps)
            std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
            print(f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: '
                  f'{max(gaps):.3f}s std dev: {std:.5f}s window: {len(window)}', flush=True)
            reports += 1
    return 0
