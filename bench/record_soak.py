"""
Soak the recorder core: 5 topics at 100 Hz for N minutes, then count what reached the bag.

In-process variant: one producer thread per topic calls ``BagRecorder.write`` at its rate, as a
subscription callback would. Every message carries a unique receive time, so the check is exact:
the set of (topic, time) in the bag must equal the set sent (zero loss, no duplicates). CPU and
memory of this process (the recorder plus five light producers) are sampled with psutil.

    .venv/bin/python bench/record_soak.py --minutes 10 --storage mcap
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shutil
import sys
import tempfile
import threading
import time

import numpy as np
import psutil
from rosbags.highlevel import AnyReader

from worm_bag.recorder import BagRecorder, format_progress
from worm_bag.samples import random_cdr


TOPICS = {
    '/worm/joint_states': 'sensor_msgs/msg/JointState',
    '/worm/twin/joint_states': 'sensor_msgs/msg/JointState',
    '/worm/controller/state': 'worm_msgs/msg/ControllerState',
    '/worm/odom': 'nav_msgs/msg/Odometry',
    '/worm/range': 'sensor_msgs/msg/Range',
}


def stamp_of(base_ns: int, k: int, index: int, rate: float) -> int:
    """Receive time of message ``k`` of topic ``index``: on its period, unique per topic."""
    return base_ns + k * int(1e9 / rate) + index


def produce(rec: BagRecorder, topic: str, raw: bytes, index: int, rate: float, end: float,
            base_ns: int, sent: list[int], errors: list[str]) -> None:
    """Write ``raw`` at ``rate`` until ``end`` with receive times unique per topic."""
    period = 1.0 / rate
    start = time.monotonic()
    k = 0
    while True:
        due = start + k * period
        if due >= end:
            return
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # pacing a producer, not synchronisation
        try:
            rec.write(topic, raw, stamp_of(base_ns, k, index, rate))
        except Exception as err:
            errors.append(f'{topic}: {err}')
            return
        sent.append(k)
        k += 1


def sample_process(proc: psutil.Process, stop: threading.Event, rss: list[int]) -> None:
    """Peak resident memory, sampled every 0.5 s."""
    while not stop.wait(0.5):
        rss.append(proc.memory_info().rss)


def check(bag: Path, sent: dict[str, list[int]], base_ns: int,
          rate: float) -> dict[str, dict[str, int]]:
    """Per topic: sent, in the bag, missing, duplicated."""
    got: dict[str, list[int]] = {t: [] for t in sent}
    index = {t: i for i, t in enumerate(sent)}
    with AnyReader([bag]) as reader:
        for conn, stamp, _ in reader.messages():
            got[conn.topic].append((stamp - base_ns - index[conn.topic]) // int(1e9 / rate))
    return {t: {'sent': len(sent[t]), 'in_bag': len(got[t]),
                'missing': len(set(sent[t]) - set(got[t])),
                'duplicated': len(got[t]) - len(set(got[t]))} for t in sent}


def soak(minutes: float, storage: str, rate: float, folder: Path) -> dict[str, object]:
    """Run the soak into ``folder / 'bag'`` and return the figures."""
    proc = psutil.Process()
    rng = np.random.default_rng(0)
    bag = folder / 'bag'
    rec = BagRecorder(bag, storage).open()
    for topic, msgtype in TOPICS.items():
        rec.add_topic(topic, msgtype)
    sent: dict[str, list[int]] = {t: [] for t in TOPICS}
    errors: list[str] = []
    rss: list[int] = [proc.memory_info().rss]
    stop = threading.Event()
    sampler = threading.Thread(target=sample_process, args=(proc, stop, rss), daemon=True)
    sampler.start()
    cpu0, wall0 = proc.cpu_times(), time.monotonic()
    end = wall0 + 60.0 * minutes
    base_ns = time.time_ns()
    producers = [threading.Thread(target=produce, args=(rec, t, random_cdr(m, rng), i, rate,
                                                        end, base_ns, sent[t], errors))
                 for i, (t, m) in enumerate(TOPICS.items())]
    for p in producers:
        p.start()
    while any(p.is_alive() for p in producers):
        producers[0].join(timeout=10.0)
        print(format_progress(rec.stats()), file=sys.stderr)
    for p in producers:
        p.join()
    stats = rec.close()
    cpu1, wall = proc.cpu_times(), time.monotonic() - wall0
    stop.set()
    per_topic = check(bag, sent, base_ns, rate)
    lost = sum(v['missing'] for v in per_topic.values())
    return {
        'storage': storage, 'minutes': minutes, 'rate_hz': rate, 'topics': len(TOPICS),
        'sent': sum(len(v) for v in sent.values()), 'in_bag': stats.total, 'lost': lost,
        'duplicated': sum(v['duplicated'] for v in per_topic.values()),
        'per_topic': per_topic, 'errors': errors,
        'cpu_percent': round(100.0 * ((cpu1.user + cpu1.system) - (cpu0.user + cpu0.system))
                             / wall, 1),
        'rss_peak_mb': round(max(rss) / 1e6, 1), 'rss_start_mb': round(rss[0] / 1e6, 1),
        'bag_mb': round(stats.size_bytes / 1e6, 2), 'wall_s': round(wall, 2),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--storage', choices=['mcap', 'sqlite3'], default='mcap')
    parser.add_argument('--rate', type=float, default=100.0, help='Hz per topic')
    parser.add_argument('--out', help='keep the bag in this folder (default: a temporary one)')
    args = parser.parse_args(argv)
    folder = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix='record_soak_'))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        result = soak(args.minutes, args.storage, args.rate, folder)
    finally:
        if not args.out:
            shutil.rmtree(folder, ignore_errors=True)
    print(json.dumps(result, indent=2))
    return 0 if result['lost'] == 0 and not result['errors'] else 1


if __name__ == '__main__':
    sys.exit(main())
