from pathlib import Path
import sqlite3
import threading

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
import yaml

from worm_bag.errors import BagClosedError, BagTopicError, BagWriteError
from worm_bag.qos import DEFAULT_QOS, QosProfile, SENSOR_DATA_QOS
from worm_bag.recorder import BagRecorder, FLUSH_MARGIN, format_progress
from worm_bag.samples import PUBLISHED_TYPES, random_cdr
from worm_dds.typestore import typestore


STORAGES = ['mcap', 'sqlite3']


def read_all(path: Path) -> list[tuple[str, str, int, bytes]]:
    """Read with the definitions stored in the bag only (no default type store)."""
    with AnyReader([path]) as reader:
        out = []
        for conn, stamp, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)  # the stored definition decodes it
            out.append((conn.topic, conn.msgtype, stamp, bytes(raw)))
        return out


def metadata(path: Path) -> dict:
    return yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@pytest.mark.parametrize('storage', STORAGES)
def test_every_published_type_round_trips_with_its_stored_definition(tmp_path, storage):
    rng = np.random.default_rng(7)
    bag = tmp_path / 'bag'
    sent = []
    with BagRecorder(bag, storage) as rec:
        for k, msgtype in enumerate(PUBLISHED_TYPES):
            topic = f'/worm/t{k}'
            rec.add_topic(topic, msgtype, [DEFAULT_QOS])
            for i in range(3):
                raw = random_cdr(msgtype, rng)
                stamp = 1_700_000_000_000_000_000 + 1_000_000 * (10 * k + i)
                rec.write(topic, raw, stamp)
                sent.append((topic, msgtype, stamp, raw))
    got = read_all(bag)
    assert sorted(got) == sorted(sent)


@pytest.mark.parametrize('storage', STORAGES)
def test_metadata_is_jazzy_version_9_with_hashes_qos_and_counts(tmp_path, storage):
    bag = tmp_path / 'bag'
    rng = np.random.default_rng(0)
    with BagRecorder(bag, storage) as rec:
        rec.add_topic('/worm/range', 'sensor_msgs/Range', [SENSOR_DATA_QOS])
        rec.add_topic('/worm/gait/status', 'worm_msgs::msg::dds_::GaitStatus_', [DEFAULT_QOS])
        for i in range(4):
            rec.write('/worm/range', random_cdr('sensor_msgs/msg/Range', rng), 100 + i)
        rec.write('/worm/gait/status', random_cdr('worm_msgs/msg/GaitStatus', rng), 150)
    info = metadata(bag)
    assert info['version'] == 9
    assert info['ros_distro'] == 'jazzy'
    assert info['storage_identifier'] == storage
    assert info['message_count'] == 5
    assert info['starting_time']['nanoseconds_since_epoch'] == 100
    assert info['duration']['nanoseconds'] == 50
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    rng_meta = topics['/worm/range']['topic_metadata']
    assert topics['/worm/range']['message_count'] == 4
    assert rng_meta['type'] == 'sensor_msgs/msg/Range'
    assert rng_meta['serialization_format'] == 'cdr'
    assert rng_meta['type_description_hash'] == typestore().hash_rihs01('sensor_msgs/msg/Range')
    qos = rng_meta['offered_qos_profiles'][0]
    assert (qos['reliability'], qos['durability'], qos['history'], qos['depth']) == \
        ('best_effort', 'volatile', 'keep_last', 5)
    assert qos['deadline'] == {'sec': 9223372036, 'nsec': 854775807}
    assert topics['/worm/gait/status']['topic_metadata']['type'] == 'worm_msgs/msg/GaitStatus'


def test_sqlite3_bag_holds_message_definitions_table(tmp_path):
    bag = tmp_path / 'bag'
    with BagRecorder(bag, 'sqlite3') as rec:
        rec.add_topic('/worm/controller/state', 'worm_msgs/msg/ControllerState')
    with sqlite3.connect(bag / 'bag.db3') as db:
        rows = dict(db.execute('SELECT topic_type, encoding FROM message_definitions'))
        text = db.execute('SELECT encoded_message_definition FROM message_definitions').fetchone()
    assert rows == {'worm_msgs/msg/ControllerState': 'ros2msg'}
    assert 'ControlComponent[] components' in text[0]


def test_mcap_channels_carry_qos_and_type_hash(tmp_path):
    bag = tmp_path / 'bag'
    with BagRecorder(bag, 'mcap') as rec:
        rec.add_topic('/worm/odom', 'nav_msgs/msg/Odometry', [DEFAULT_QOS])
    data = (bag / 'bag.mcap').read_bytes()
    assert b'topic_type_hash' in data
    assert typestore().hash_rihs01('nav_msgs/msg/Odometry').encode() in data
    assert b'nav_msgs/msg/Odometry' in data and b'reliability: reliable' in data


@pytest.mark.parametrize('storage', STORAGES)
def test_topic_added_late_is_recorded_from_then_on(tmp_path, storage):
    bag = tmp_path / 'bag'
    rng = np.random.default_rng(1)
    with BagRecorder(bag, storage) as rec:
        rec.add_topic('/worm/joint_states', 'sensor_msgs/msg/JointState')
        for i in range(10):
            rec.write('/worm/joint_states', random_cdr('sensor_msgs/msg/JointState', rng), i)
            if i == 5:
                rec.flush()
                rec.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
            if i > 5:
                rec.write('/clock', random_cdr('rosgraph_msgs/msg/Clock', rng), i)
    topics = [t for t, *_ in read_all(bag)]
    assert topics.count('/worm/joint_states') == 10 and topics.count('/clock') == 4


def test_adding_a_topic_again_with_the_same_type_is_a_no_op(tmp_path):
    with BagRecorder(tmp_path / 'bag') as rec:
        rec.add_topic('/a', 'sensor_msgs/msg/Range')
        rec.add_topic('/a', 'sensor_msgs/Range')
        with pytest.raises(BagTopicError, match='/a is recorded as sensor_msgs/msg/Range'):
            rec.add_topic('/a', 'nav_msgs/msg/Odometry')


def test_unknown_type_without_definition_is_refused(tmp_path):
    with BagRecorder(tmp_path / 'bag') as rec:
        with pytest.raises(BagTopicError, match='foo_msgs/msg/Bar is not in the type store'):
            rec.add_topic('/x', 'foo_msgs/msg/Bar')
        with pytest.raises(BagTopicError, match='not a ROS 2 type name'):
            rec.add_topic('/x', 'Bar')


def test_write_to_a_topic_never_added_names_the_known_ones(tmp_path):
    with BagRecorder(tmp_path / 'bag') as rec:
        rec.add_topic('/a', 'rosgraph_msgs/msg/Clock')
        with pytest.raises(BagTopicError, match=r'topic /b was not added; known: /a'):
            rec.write('/b', b'', 0)


def test_close_is_idempotent_and_write_after_close_is_refused(tmp_path):
    rec = BagRecorder(tmp_path / 'bag').open()
    rec.add_topic('/a', 'rosgraph_msgs/msg/Clock')
    rec.write('/a', random_cdr('rosgraph_msgs/msg/Clock', np.random.default_rng(0)), 5)
    first = rec.close()
    second = rec.close()
    assert first.total == second.total == 1 and second.closed
    with pytest.raises(BagClosedError, match='is closed, not open'):
        rec.write('/a', b'', 6)


def test_opening_over_an_existing_directory_names_it(tmp_path):
    (tmp_path / 'bag').mkdir()
    with pytest.raises(BagWriteError, match=r'cannot create bag .*bag: .*exists already'):
        BagRecorder(tmp_path / 'bag').open()


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="storage 'rosbag1' is not one of mcap, sqlite3"):
        BagRecorder('x', 'rosbag1')
    with pytest.raises(ValueError, match='flush_period 0 must be > 0'):
        BagRecorder('x', flush_period=0)
    with pytest.raises(ValueError, match="QoS reliability 'sometimes'"):
        QosProfile(reliability='sometimes')


@pytest.mark.parametrize('storage', STORAGES)
def test_flush_happens_when_the_injected_clock_passes_the_period(tmp_path, storage):
    clock = FakeClock()
    rng = np.random.default_rng(2)
    with BagRecorder(tmp_path / 'bag', storage, flush_period=1.0, clock=clock) as rec:
        rec.add_topic('/a', 'sensor_msgs/msg/Range')
        for i in range(5):
            rec.write('/a', random_cdr('sensor_msgs/msg/Range', rng), i)
        assert rec.stats().durable_count == 0
        clock.now = 1.0
        rec.write('/a', random_cdr('sensor_msgs/msg/Range', rng), 5)
        assert rec.stats().durable_count == 6
        assert metadata(tmp_path / 'bag')['message_count'] == 6


@pytest.mark.parametrize('storage', STORAGES)
def test_no_message_waits_a_whole_flush_period_for_its_flush(tmp_path, storage):
    """Due FLUSH_MARGIN early, counted from the oldest pending message: a SIGKILL loses < 1 s."""
    clock = FakeClock()
    rng = np.random.default_rng(3)
    with BagRecorder(tmp_path / 'bag', storage, flush_period=1.0, clock=clock) as rec:
        rec.add_topic('/a', 'sensor_msgs/msg/Range')
        assert rec.flush_due_in() == float('inf')    # nothing pending: no wake-up needed
        clock.now = 0.7                              # idle since open: the clock starts later
        rec.write('/a', random_cdr('sensor_msgs/msg/Range', rng), 0)
        assert rec.flush_due_in() == pytest.approx(1.0 - FLUSH_MARGIN)
        clock.now = 1.55
        rec.write('/a', random_cdr('sensor_msgs/msg/Range', rng), 1)
        assert rec.stats().durable_count == 0        # the first is 0.85 s old
        clock.now = 0.7 + 1.0 - FLUSH_MARGIN + 1e-9
        rec.flush_if_due()                           # the record loop's wake-up
        assert rec.stats().durable_count == 2
        assert rec.flush_due_in() == float('inf')


@pytest.mark.parametrize('storage', STORAGES)
def test_concurrent_writers_lose_nothing(tmp_path, storage):
    bag = tmp_path / 'bag'
    raw = random_cdr('sensor_msgs/msg/JointState', np.random.default_rng(3))
    clock = FakeClock()
    with BagRecorder(bag, storage, chunk_bytes=20_000, clock=clock) as rec:
        for k in range(4):
            rec.add_topic(f'/t{k}', 'sensor_msgs/msg/JointState')

        def pump(k: int) -> None:
            for i in range(500):
                rec.write(f'/t{k}', raw, i * 1000 + k)
                clock.now += 0.01  # flushes from every thread, too

        threads = [threading.Thread(target=pump, args=(k,)) for k in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        stats = rec.stats()
    assert stats.counts == {f'/t{k}': 500 for k in range(4)}
    assert len(read_all(bag)) == 2000


def test_progress_line_names_topics_counts_and_size(tmp_path):
    with BagRecorder(tmp_path / 'bag') as rec:
        rec.add_topic('/a', 'rosgraph_msgs/msg/Clock')
        rec.write('/a', random_cdr('rosgraph_msgs/msg/Clock', np.random.default_rng(0)), 0)
        line = format_progress(rec.stats())
    assert line.startswith('1 msgs (/a 1), ') and ' MB, ' in line
