"""
``worm topic list | echo | pub | hz``: the ``ros2 topic`` subset, on whichever runtime is active.

Works against our nodes and real ROS 2 nodes alike: topics and types come from DDS discovery (or
rclpy's graph), and echo picks a QoS compatible with the topic's publishers as ros2cli does.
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

    def wait_until(self, ready: Callable[[], bool], timeout: float | None,
                   entities: Sequence[Any] = ()) -> bool:
        """
        Sleep until ``ready()`` (True), the timeout (False) or SIGINT/SIGTERM (raises).

        On the DDS backend the wait is event-driven (discovery and matching wake it); under
        rclpy it spins the node in 0.1 s slices, as rclpy's own waits poll.
        """
        if self.ros.BACKEND == 'dds':
            done = self.node.context.wait_for(ready, timeout, entities)
        else:
            end = None if timeout is None else time.monotonic() + timeout
            while not (done := ready()) and self.ros.ok():
                if end is not None and time.monotonic() > end:
                    break
                self.ros.spin_once(self.node, timeout_sec=0.1)
        if not done and not self.ros.ok():
            raise self.ros.ExternalShutdownException()
        return bool(done)

    def wait_for_type(self, topic: str, timeout: float | None) -> str:
        fq = self.node.resolve_topic_name(topic)
        found: list[str] = []

        def ready() -> bool:
            found.extend(str(types[0]) for name, types in self.node.get_topic_names_and_types()
                         if name == fq and types)
            return bool(found)
        if not ready():
            print(f'WARNING: topic [{fq}] does not appear to be published yet', file=sys.stderr)
            if not self.wait_until(ready, timeout):
                raise WormError(f'topic {fq} has no publisher (waited {timeout} s)')
        return found[0]


def _list(args: argparse.Namespace) -> int:
    with _Session() as s:
        wait = args.wait
        if wait is None:
            wait = 0.5 if s.ros.BACKEND == 'dds' else FASTDDS_DISCOVERY_S
        s.spin_for(wait)
        for name, types in s.node.get_topic_names_and_types():
            print(f'{name} [{", ".join(types)}]' if args.show_types else name)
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
        type_name = args.type or s.wait_for_type(topic, args.timeout)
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
                         () if writer is None else (writer,))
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
        cls = messages.get(s.wait_for_type(topic, None))
        stamps: list[float] = []
        s.node.create_subscription(cls, topic, lambda _m: stamps.append(time.monotonic()),
                                   _echo_qos(s, topic), raw=True)
        reports = 0
        while s.ros.ok() and (not args.count or reports < args.count):
            s.spin_for(1.0)
            window = stamps[-args.window:]
            if len(window) < 2:
                print('no new messages', flush=True)
                continue
            gaps = [b - a for a, b in zip(window, window[1:], strict=False)]
            mean = sum(gaps) / len(gaps)
            std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
            print(f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: '
                  f'{max(gaps):.3f}s std dev: {std:.5f}s window: {len(window)}', flush=True)
            reports += 1
    return 0
