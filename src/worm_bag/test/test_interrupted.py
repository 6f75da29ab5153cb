"""Recordings that end badly: SIGKILL, SIGTERM, a file-size limit standing in for a full disk."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
from rosbags.highlevel import AnyReader
import yaml

from worm_bag.recorder import FLUSH_MARGIN


STORAGES = ['mcap', 'sqlite3']

#: Writes FLUSHED messages, flushes, writes MORE without flushing, reports, then waits.
KILLED_CHILD = '''
import sys, numpy as np
from worm_bag.recorder import BagRecorder
from worm_bag.samples import random_cdr
bag, storage = sys.argv[1], sys.argv[2]
rng = np.random.default_rng(0)
rec = BagRecorder(bag, storage, flush_period=1e9).open()
rec.add_topic('/worm/joint_states', 'sensor_msgs/msg/JointState')
for i in range(300):
    rec.write('/worm/joint_states', random_cdr('sensor_msgs/msg/JointState', rng), i)
rec.flush()
rec.add_topic('/worm/odom', 'nav_msgs/msg/Odometry')
for i in range(200):
    rec.write('/worm/odom', random_cdr('nav_msgs/msg/Odometry', rng), 300 + i)
print('ready', flush=True)
sys.stdin.read()
'''

#: Records from an in-process source until SIGTERM, then prints how many messages it delivered.
TERMINATED_CHILD = '''
import sys, threading, numpy as np
from worm_bag.source import DiscoveredTopic
from worm_bag.samples import random_cdr
from worm_bag.verbs.bag import record_with
import argparse

class Source:
    def __init__(self):
        self.delivered = 0
        self.stop = threading.Event()
        self.thread = None
    def topics(self):
        return [DiscoveredTopic('/worm/range', 'sensor_msgs/msg/Range')]
    def subscribe(self, topic, callback):
        raw = random_cdr('sensor_msgs/msg/Range', np.random.default_rng(0))
        def pump():
            while not self.stop.is_set():
                callback(topic.name, raw, self.delivered)
                self.delivered += 1
                if self.delivered == 100:
                    print('ready', flush=True)
                self.stop.wait(0.001)
        self.thread = threading.Thread(target=pump)
        self.thread.start()
    def close(self):
        self.stop.set()
        self.thread.join()

src = Source()
args = argparse.Namespace(output=sys.argv[1], storage=sys.argv[2], topics=['/worm/range'],
                          all=False, flush_period=1e9, fsync=False)
record_with(src, args)
print('delivered', src.delivered, flush=True)
'''

#: Records stamped messages at 100 Hz through the record loop (flush period 1 s) until killed.
PACED_CHILD = '''
import argparse, sys, threading, time, numpy as np
from worm_bag.source import DiscoveredTopic
from worm_bag.samples import random_cdr
from worm_bag.verbs.bag import record_with

class Source:
    def __init__(self):
        self.stop = threading.Event()
    def topics(self):
        return [DiscoveredTopic('/worm/range', 'sensor_msgs/msg/Range')]
    def subscribe(self, topic, callback):
        raw = random_cdr('sensor_msgs/msg/Range', np.random.default_rng(0))
        def pump():
            start = time.monotonic()
            said = False
            while not self.stop.is_set():
                callback(topic.name, raw, time.time_ns())
                if not said and time.monotonic() - start > float(sys.argv[3]):
                    print('ready', flush=True)
                    said = True
                self.stop.wait(0.01)
        threading.Thread(target=pump, daemon=True).start()
    def close(self):
        self.stop.set()

args = argparse.Namespace(output=sys.argv[1], storage=sys.argv[2], topics=['/worm/range'],
                          all=False, flush_period=1.0, fsync=False)
record_with(Source(), args)
'''

#: Writes until the file-size limit makes a write fail; reports the error and durable count.
FULL_DISK_CHILD = '''
import resource, signal, sys, numpy as np
from worm_bag.errors import BagWriteError
from worm_bag.recorder import BagRecorder
from worm_bag.samples import random_cdr
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
bag, storage = sys.argv[1], sys.argv[2]
rec = BagRecorder(bag, storage, flush_period=1e9).open()
rec.add_topic('/worm/odom', 'nav_msgs/msg/Odometry')
raw = random_cdr('nav_msgs/msg/Odometry', np.random.default_rng(0))
resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
try:
    for i in range(100_000):
        rec.write('/worm/odom', raw, i)
        if i % 25 == 24:
            rec.flush()
except BagWriteError as err:
    print('error', err, flush=True)
    print('durable', rec.stats().durable_count, flush=True)
rec.close()
'''


def count(bag: Path) -> dict[str, int]:
    with AnyReader([bag]) as reader:
        out: dict[str, int] = {}
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            out[conn.topic] = out.get(conn.topic, 0) + 1
        return out


def spawn(script: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-c', script, *args], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_ready(proc: subprocess.Popen) -> None:
    line = proc.stdout.readline()  # blocks until the child reports (or dies: '')
    assert line.strip() == 'ready', proc.stderr.read()


@pytest.mark.parametrize('storage', STORAGES)
def test_sigkill_keeps_exactly_the_messages_of_the_last_flush(tmp_path, storage):
    bag = tmp_path / 'bag'
    proc = spawn(KILLED_CHILD, str(bag), storage)
    wait_ready(proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert count(bag) == {'/worm/joint_states': 300}
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == 300


def last_stamp_ns(bag: Path) -> int:
    with AnyReader([bag]) as reader:
        return max((stamp for _, stamp, _ in reader.messages()), default=0)


@pytest.mark.parametrize('storage', STORAGES)
@pytest.mark.parametrize('after', [0.3, 1.2, 2.5])
def test_a_sigkill_loses_less_than_the_flush_period(tmp_path, storage, after):
    """Killed at any moment, the bag holds every message older than ``--flush-period`` (1 s)."""
    bag = tmp_path / 'bag'
    proc = spawn(PACED_CHILD, str(bag), storage, str(after))
    wait_ready(proc)
    killed = time.time_ns()
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    if after < 1.0 - FLUSH_MARGIN:   # nothing was due yet: an empty bag that opens
        assert set(count(bag)) <= {'/worm/range'}
        return
    lost = (killed - last_stamp_ns(bag)) * 1e-9
    assert 0 < lost < 1.0, f'{lost:.3f} s of messages lost'


@pytest.mark.parametrize('storage', STORAGES)
def test_sigterm_closes_the_bag_with_every_delivered_message(tmp_path, storage):
    bag = tmp_path / 'bag'
    proc = spawn(TERMINATED_CHILD, str(bag), storage)
    wait_ready(proc)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    delivered = int(out.split('delivered')[1])
    assert delivered >= 100
    assert count(bag) == {'/worm/range': delivered}


@pytest.mark.parametrize('storage', STORAGES)
def test_a_full_disk_is_reported_with_the_path_and_leaves_the_flushed_bag(tmp_path, storage):
    bag = tmp_path / 'bag'
    proc = spawn(FULL_DISK_CHILD, str(bag), storage)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    lines = dict(line.split(' ', 1) for line in out.strip().splitlines())
    assert f'writing bag {bag} failed' in lines['error']
    durable = int(lines['durable'])
    assert durable > 0 and durable % 25 == 0
    assert count(bag) == {'/worm/odom': durable}
    assert max(p.stat().st_size for p in bag.iterdir()) <= 200_000
    assert os.access(bag / 'metadata.yaml', os.R_OK)
