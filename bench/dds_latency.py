"""
Process-to-process JointState ping-pong: our runtime against raw Cyclone DDS, in one run.

Three transports: ``ours`` (worm_common's runtime: nodes, executor, compiled codec), ``raw``
(cyclonedds' Python API: IdlStruct write, WaitSet, take, what a cyclonedds user writes) and
``bytes`` (the same DDS entities with pre-serialised bytes: the transport's floor with no Python
(de)serialisation in the timed path).

    .venv/bin/python bench/dds_latency.py [--count 2000] [--rate 100] [--rounds 4]

For each transport a pong process echoes every JointState it receives, with its header stamp
set to the moment it received it; the ping side measures round trips at a fixed rate (default
100 Hz) and as fast as possible (one message in flight). Both processes read the same
CLOCK_MONOTONIC, so the one-way latency (ping's publish to pong's callback) is measured, not
halved from the round trip. Raw and ours alternate in ``--rounds`` rounds (fresh processes each)
so that drift of the machine's state falls on both alike. Prints p50/p99 of round trip and
one-way latency, messages per second and the ratios ours / raw. Loopback only, in a private
domain.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import struct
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
_ANY = SampleState.Any | ViewState.Any | InstanceState.Any
#: header.stamp (int32 sec, uint32 nanosec) right after the 4-byte CDR header.
_STAMP = struct.Struct('<iI')
KINDS = ('raw', 'ours', 'bytes')


def _msg(seq: int) -> Any:
    from worm_common import messages
    return messages.JointState(name=list(NAMES), position=[float(seq)] * 5,
                               velocity=[0.0] * 5, effort=[])


def _now_stamp(stamp: Any) -> None:
    """Set a builtin_interfaces/Time in place to CLOCK_MONOTONIC now (shared by processes)."""
    stamp.sec, stamp.nanosec = divmod(time.monotonic_ns(), 10**9)


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 10**9 + int(stamp.nanosec)


# Raw Cyclone DDS ---------------------------------------------------------------------------
def _raw_endpoints(out_topic: str, in_topic: str) -> tuple[Any, Any, Any, WaitSet]:
    from cyclonedds.domain import Domain

    from worm_dds.config import cyclone_config, discovery_options
    from worm_dds.qos import QoSProfile, to_cyclone
    from worm_dds.typesupport import message_class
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
                _now_stamp(sample.header.stamp)
                writer.write(sample)


def raw_ping(schedule: list[float]) -> list[tuple[float, float]]:
    _dp, writer, reader, waitset = _raw_endpoints('rt/ping', 'rt/pong')
    _wait_matched(lambda: len(writer.get_matched_subscriptions()) and
                  len(reader.get_matched_publications()))

    def once(seq: int) -> tuple[int, int]:
        sent = time.monotonic_ns()
        writer.write(_msg(seq))
        while True:
            waitset.wait(10**9)
            for sample in reader.take(N=64):
                if sample.sample_info.valid_data and int(sample.position[0]) == seq:
                    return sent, _stamp_ns(sample.header.stamp)
    return _run(schedule, once)


# Cyclone DDS with pre-serialised bytes: the transport without Python (de)serialisation ------
def _taken(reader: Any) -> list[Any]:
    """Up to 64 samples of ``reader`` (a worm_dds.private.RawReader); [] on none."""
    samples = reader.take(_ANY, 64)
    return samples if isinstance(samples, list) else []


def bytes_pong() -> None:
    from worm_dds.private import RawReader, RawWriter
    _dp, writer, reader, waitset = _raw_endpoints('rt/pong', 'rt/ping')
    raw_writer, raw_reader = RawWriter(writer), RawReader(reader)
    print('ready', flush=True)
    while True:
        waitset.wait(10**9)
        for data, info in _taken(raw_reader):
            if info.valid_data:
                reply = bytearray(data)
                _STAMP.pack_into(reply, 4, *divmod(time.monotonic_ns(), 10**9))
                raw_writer.write(bytes(reply))


def bytes_ping(schedule: list[float]) -> list[tuple[float, float]]:
    from worm_dds.cdr import codec
    from worm_dds.private import RawReader, RawWriter
    _dp, writer, reader, waitset = _raw_endpoints('rt/ping', 'rt/pong')
    raw_writer, raw_reader = RawWriter(writer), RawReader(reader)
    _wait_matched(lambda: len(writer.get_matched_subscriptions()) and
                  len(reader.get_matched_publications()))
    serialize = codec(type(_msg(0))).serialize

    def once(seq: int) -> tuple[int, int]:
        request = serialize(_msg(seq))  # before the clock starts: no serialisation measured
        sent = time.monotonic_ns()
        raw_writer.write(request)
        while True:
            waitset.wait(10**9)
            for data, info in _taken(raw_reader):
                if info.valid_data and data[12:] == request[12:]:
                    sec, nsec = _STAMP.unpack_from(data, 4)
                    return sent, int(sec) * 10**9 + int(nsec)
    return _run(schedule, once)


# Our runtime -------------------------------------------------------------------------------
def ours_pong() -> None:
    from worm_common import messages, ros
    ros.init(args=[])
    node = ros.Node('pong')
    pub = node.create_publisher(messages.JointState, 'pong', 10)

    def echo(msg: Any) -> None:
        _now_stamp(msg.header.stamp)
        pub.publish(msg)
    node.create_subscription(messages.JointState, 'ping', echo, 10)
    print('ready', flush=True)
    ros.spin(node)


def ours_ping(schedule: list[float]) -> list[tuple[float, float]]:
    from worm_common import messages, ros
    ros.init(args=[])
    node = ros.Node('ping')
    pub = node.create_publisher(messages.JointState, 'ping', 10)
    got: list[tuple[int, int]] = []
    node.create_subscription(
        messages.JointState, 'pong',
        lambda m: got.append((int(m.position[0]), _stamp_ns(m.header.stamp))), 10)
    executor = ros.SingleThreadedExecutor()
    executor.add_node(node)
    _wait_matched(lambda: pub.get_subscription_count() and node.count_publishers('pong'))

    def once(seq: int) -> tuple[int, int]:
        sent = time.monotonic_ns()
        pub.publish(_msg(seq))
        while not got or got[-1][0] != seq:
            executor.spin_once(timeout_sec=1.0)
        return sent, got[-1][1]
    return _run(schedule, once)


# Common ------------------------------------------------------------------------------------
def _wait_matched(check: Callable[[], Any], timeout: float = 10.0) -> None:
    end = time.monotonic() + timeout
    while not check():
        if time.monotonic() > end:
            raise SystemExit('ping and pong never matched')
        time.sleep(0.01)


def _run(schedule: list[float],
         once: Callable[[int], tuple[int, int]]) -> list[tuple[float, float]]:
    """(round trip, one-way) [s] per send; ``once`` returns its send time and the pong's [ns]."""
    for seq in range(50):  # warm-up
        once(10**6 + seq)
    out = []
    start = time.perf_counter()
    for seq, at in enumerate(schedule):
        delay = start + at - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        sent, pong_at = once(seq)
        out.append(((time.monotonic_ns() - sent) * 1e-9, (pong_at - sent) * 1e-9))
    return out


def _round(kind: str, schedule: list[float]) -> list[tuple[float, float]]:
    """One round: a fresh pong and ping process of ``kind``; the ping's samples."""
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
        return [tuple(x) for x in json.loads(child.stdout.strip().splitlines()[-1])]
    finally:
        pong.terminate()
        pong.wait(10)


def _stats(samples: list[tuple[float, float]], span: float) -> dict[str, float]:
    rtt = sorted(s[0] * 1e3 for s in samples)
    one = sorted(s[1] * 1e3 for s in samples)
    p99 = int(0.99 * (len(rtt) - 1))
    return {'p50_rtt': statistics.median(rtt), 'p99_rtt': rtt[p99],
            'p50_one': statistics.median(one), 'p99_one': one[p99],
            'msgs_per_s': len(samples) / (span if span > 0 else sum(s[0] for s in samples))}


def _print(rows: dict[tuple[str, str], dict[str, float]], count: int, rounds: int) -> None:
    print(f'JointState (5 joints) between two processes, {count} samples per transport and '
          f"load in {rounds} rounds of rotating order; one-way = send to the pong's receipt")
    print('| load | transport | p50 RTT | p99 RTT | p50 one-way | p99 one-way | msgs/s |')
    print('|---|---|---|---|---|---|---|')
    for (label, kind), r in rows.items():
        print(f'| {label} | {kind} | {r["p50_rtt"]:.3f} ms | {r["p99_rtt"]:.3f} ms | '
              f'{r["p50_one"]:.3f} ms | {r["p99_one"]:.3f} ms | {r["msgs_per_s"]:.0f} |')
    for label in dict.fromkeys(k[0] for k in rows):
        ours, raw = rows[(label, 'ours')], rows[(label, 'raw')]
        print(f'ours / raw at {label}: p50 RTT {ours["p50_rtt"] / raw["p50_rtt"]:.2f}x, '
              f'p50 one-way {ours["p50_one"] / raw["p50_one"]:.2f}x, '
              f'p99 one-way {ours["p99_one"] / raw["p99_one"]:.2f}x')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=2000, help='samples per transport and load')
    parser.add_argument('--rate', type=float, default=100.0)
    parser.add_argument('--rounds', type=int, default=4, help='alternating rounds to split into')
    parser.add_argument('--role', help=argparse.SUPPRESS)
    parser.add_argument('--schedule', help=argparse.SUPPRESS)
    args = parser.parse_args()
    pongs = {'raw-pong': raw_pong, 'ours-pong': ours_pong, 'bytes-pong': bytes_pong}
    pings = {'raw-ping': raw_ping, 'ours-ping': ours_ping, 'bytes-ping': bytes_ping}
    if args.role in pongs:
        pongs[args.role]()
        return
    if args.role in pings:
        print(json.dumps(pings[args.role](json.loads(args.schedule))))
        return
    per_round = max(1, args.count // max(1, args.rounds))
    paced = [i / args.rate for i in range(per_round)]
    rows = {}
    for label, schedule in ((f'{args.rate:g} Hz', paced), ('as fast as possible',
                                                          [0.0] * per_round)):
        pooled: dict[str, list[tuple[float, float]]] = {kind: [] for kind in KINDS}
        for n in range(args.rounds):
            for kind in KINDS[n % 3:] + KINDS[:n % 3]:  # rotate the order round by round
                pooled[kind] += _round(kind, schedule)
        span = schedule[-1] * args.rounds
        for kind, samples in pooled.items():
            rows[(label, kind)] = _stats(samples, span)
    _print(rows, per_round * args.rounds, args.rounds)


if __name__ == '__main__':
    main()
