"""
Process-to-process JointState ping-pong: our runtime against raw Cyclone DDS, in one run.

    .venv/bin/python bench/dds_latency.py [--count 2000] [--rate 100]

For each transport a pong process echoes every JointState it receives; the ping side measures
round trips at a fixed rate (default 100 Hz) and as fast as possible (one message in flight), and
prints p50/p99 round-trip times, messages per second and the ratio ours / raw. Loopback only, in
a private domain.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from typing import Any, Callable

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


ENV = {
    'ROS_DOMAIN_ID': str(190 + os.getpid() % 40),
    'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
    'CYCLONEDDS_URI': (f'<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/>'
                       f'</Interfaces></General><Discovery><Tag>bench-{os.getpid()}</Tag>'
                       '</Discovery></Domain></CycloneDDS>'),
}
NAMES = [f'joint_{i}' for i in range(1, 6)]


def _msg(seq: int) -> Any:
    from worm_common import messages
    return messages.JointState(name=list(NAMES), position=[float(seq)] * 5,
                               velocity=[0.0] * 5, effort=[])


# Raw Cyclone DDS ---------------------------------------------------------------------------
def _raw_endpoints(out_topic: str, in_topic: str) -> tuple[Any, Any, Any, WaitSet]:
    from cyclonedds.domain import Domain

    from worm_common.dds.config import cyclone_config, discovery_options
    from worm_common.dds.qos import QoSProfile, to_cyclone
    from worm_common.dds.typesupport import message_class
    domain_id = int(os.environ['ROS_DOMAIN_ID'])
    Domain(domain_id, cyclone_config(discovery_options()))
    dp = DomainParticipant(domain_id)
    cls = message_class('sensor_msgs/msg/JointState')
    qos = QoSProfile(depth=10)
    writer = DataWriter(dp, Topic(dp, out_topic, cls), qos=to_cyclone(qos, writer=True))
    reader = DataReader(dp, Topic(dp, in_topic, cls), qos=to_cyclone(qos))
    waitset = WaitSet(dp)
    waitset.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))
    return dp, writer, reader, waitset


def raw_pong() -> None:
    _dp, writer, reader, waitset = _raw_endpoints('rt/pong', 'rt/ping')
    print('ready', flush=True)
    while True:
        waitset.wait(10**9)
        for sample in reader.take(N=64):
            if sample.sample_info.valid_data:
                writer.write(sample)


def raw_ping(schedule: list[float]) -> list[float]:
    _dp, writer, reader, waitset = _raw_endpoints('rt/ping', 'rt/pong')
    _wait_matched(lambda: len(writer.get_matched_subscriptions()) and
                  len(reader.get_matched_publications()))

    def once(seq: int) -> None:
        writer.write(_msg(seq))
        while True:
            waitset.wait(10**9)
            for sample in reader.take(N=64):
                if sample.sample_info.valid_data and int(sample.position[0]) == seq:
                    return
    return _run(schedule, once)


# Our runtime -------------------------------------------------------------------------------
def ours_pong() -> None:
    from worm_common import messages, ros
    ros.init(args=[])
    node = ros.Node('pong')
    pub = node.create_publisher(messages.JointState, 'pong', 10)
    node.create_subscription(messages.JointState, 'ping', pub.publish, 10)
    print('ready', flush=True)
    ros.spin(node)


def ours_ping(schedule: list[float]) -> list[float]:
    from worm_common import messages, ros
    ros.init(args=[])
    node = ros.Node('ping')
    pub = node.create_publisher(messages.JointState, 'ping', 10)
    got: list[int] = []
    node.create_subscription(messages.JointState, 'pong',
                             lambda m: got.append(int(m.position[0])), 10)
    executor = ros.SingleThreadedExecutor()
    executor.add_node(node)
    _wait_matched(lambda: pub.get_subscription_count() and node.count_publishers('pong'))

    def once(seq: int) -> None:
        pub.publish(_msg(seq))
        while not got or got[-1] != seq:
            executor.spin_once(timeout_sec=1.0)
    return _run(schedule, once)


# Common ------------------------------------------------------------------------------------
def _wait_matched(check: Callable[[], Any], timeout: float = 10.0) -> None:
    end = time.monotonic() + timeout
    while not check():
        if time.monotonic() > end:
            raise SystemExit('ping and pong never matched')
        time.sleep(0.01)


def _run(schedule: list[float], once: Callable[[int], None]) -> list[float]:
    for seq in range(50):  # warm-up
        once(10**6 + seq)
    rtts = []
    start = time.perf_counter()
    for seq, at in enumerate(schedule):
        delay = start + at - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        t0 = time.perf_counter()
        once(seq)
        rtts.append(time.perf_counter() - t0)
    return rtts


def _measure(kind: str, schedule: list[float]) -> dict[str, float]:
    env = dict(os.environ, **ENV)
    pong = subprocess.Popen([sys.executable, __file__, '--role', f'{kind}-pong'], env=env,
                            stdout=subprocess.PIPE, text=True)
    try:
        assert pong.stdout is not None
        if pong.stdout.readline().strip() != 'ready':
            raise SystemExit(f'{kind} pong failed to start')
        child = subprocess.run(
            [sys.executable, __file__, '--role', f'{kind}-ping', '--schedule',
             json.dumps(schedule)], env=env, capture_output=True, text=True, timeout=600)
        if child.returncode:
            raise SystemExit(child.stderr)
        rtts = json.loads(child.stdout.strip().splitlines()[-1])
    finally:
        pong.terminate()
        pong.wait(10)
    ms = sorted(r * 1e3 for r in rtts)
    span = schedule[-1] if schedule[-1] > 0 else sum(rtts)
    return {'p50_ms': statistics.median(ms), 'p99_ms': ms[int(0.99 * (len(ms) - 1))],
            'msgs_per_s': len(rtts) / span}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=2000)
    parser.add_argument('--rate', type=float, default=100.0)
    parser.add_argument('--role', help=argparse.SUPPRESS)
    parser.add_argument('--schedule', help=argparse.SUPPRESS)
    args = parser.parse_args()
    roles = {'raw-pong': raw_pong, 'ours-pong': ours_pong}
    if args.role in roles:
        roles[args.role]()
        return
    if args.role in ('raw-ping', 'ours-ping'):
        fn = raw_ping if args.role == 'raw-ping' else ours_ping
        print(json.dumps(fn(json.loads(args.schedule))))
        return
    paced = [i / args.rate for i in range(args.count)]
    flat = [0.0] * args.count
    rows = {}
    for label, schedule in ((f'{args.rate:g} Hz', paced), ('as fast as possible', flat)):
        for kind in ('raw', 'ours'):
            rows[(label, kind)] = _measure(kind, schedule)
    print(f'JointState (5 joints) round trip between processes, {args.count} samples each')
    print('| load | transport | p50 RTT | p99 RTT | msgs/s |')
    print('|---|---|---|---|---|')
    for (label, kind), r in rows.items():
        print(f'| {label} | {kind} | {r["p50_ms"]:.3f} ms | {r["p99_ms"]:.3f} ms | '
              f'{r["msgs_per_s"]:.0f} |')
    for label in dict.fromkeys(k[0] for k in rows):
        ratio = rows[(label, 'ours')]['p50_ms'] / rows[(label, 'raw')]['p50_ms']
        print(f'ours / raw p50 at {label}: {ratio:.2f}x')


if __name__ == '__main__':
    main()
