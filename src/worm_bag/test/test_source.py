import io
import threading

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
import yaml

from worm_bag.errors import BagTopicError, BagWriteError
from worm_bag.qos import SENSOR_DATA_QOS
from worm_bag.recorder import BagRecorder
from worm_bag.samples import random_cdr
from worm_bag.source import DiscoveredTopic, RecordSession, run_record


class ScriptedSource:
    """Discovery answers that change when the test says; callbacks are called by the test."""

    def __init__(self) -> None:
        self.visible: list[DiscoveredTopic] = []
        self.callbacks: dict[str, object] = {}
        self.closed = False

    def topics(self):
        return list(self.visible)

    def subscribe(self, topic, callback):
        self.callbacks[topic.name] = callback

    def close(self):
        self.closed = True

    def publish(self, name: str, msgtype: str, stamp: int) -> None:
        self.callbacks[name](name, random_cdr(msgtype, np.random.default_rng(stamp)), stamp)


RANGE = DiscoveredTopic('/worm/range', 'sensor_msgs/msg/Range', (SENSOR_DATA_QOS,))
STATUS = DiscoveredTopic('/worm/gait/status', 'worm_msgs/msg/GaitStatus')
CLOCK = DiscoveredTopic('/clock', 'rosgraph_msgs/msg/Clock')


def topics_in(bag) -> dict[str, int]:
    with AnyReader([bag]) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def test_named_topic_without_publisher_is_recorded_once_it_appears(tmp_path):
    src = ScriptedSource()
    with BagRecorder(tmp_path / 'bag') as rec:
        session = RecordSession(rec, src, ('/worm/range', '/worm/gait/status'))
        src.visible = [RANGE, CLOCK]
        assert [t.name for t in session.poll()] == ['/worm/range']
        assert session.waiting_for() == ['/worm/gait/status']
        src.publish('/worm/range', 'sensor_msgs/msg/Range', 1)
        src.visible = [RANGE, CLOCK, STATUS]
        assert [t.name for t in session.poll()] == ['/worm/gait/status']
        assert session.poll() == []
        src.publish('/worm/gait/status', 'worm_msgs/msg/GaitStatus', 2)
        src.publish('/worm/range', 'sensor_msgs/msg/Range', 3)
    assert topics_in(tmp_path / 'bag') == {'/worm/range': 2, '/worm/gait/status': 1}
    info = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    qos = info['rosbag2_bagfile_information']['topics_with_message_count'][0]['topic_metadata']
    assert qos['offered_qos_profiles'][0]['reliability'] == 'best_effort'


def test_all_records_every_discovered_topic(tmp_path):
    src = ScriptedSource()
    src.visible = [RANGE, CLOCK]
    with BagRecorder(tmp_path / 'bag') as rec:
        session = RecordSession(rec, src, record_all=True)
        session.poll()
        src.publish('/clock', 'rosgraph_msgs/msg/Clock', 1)
    assert topics_in(tmp_path / 'bag') == {'/worm/range': 0, '/clock': 1}


def test_a_topic_the_bag_cannot_take_is_said_once_and_the_rest_is_recorded(tmp_path):
    """An action's feedback (``pkg/action/...``) crashed the recorder of a walking robot."""
    feedback = DiscoveredTopic('/worm/walk/_action/feedback',
                               'worm_msgs/action/Walk_FeedbackMessage')
    stop = threading.Event()

    class Twice(ScriptedSource):
        looks = 0

        def topics(self):
            self.looks += 1
            if self.looks == 2:
                stop.set()      # two looks at the graph, then the recording ends
            return super().topics()
    src = Twice()
    src.visible = [feedback, RANGE]
    out = io.StringIO()
    with BagRecorder(tmp_path / 'bag') as rec:
        session = RecordSession(rec, src, record_all=True)
        run_record(session, stop, discovery_period=0.01, progress=out)
    assert src.looks == 2
    said = [line for line in out.getvalue().splitlines() if line.startswith('not recording')]
    assert len(said) == 1 and '/worm/walk/_action/feedback' in said[0], out.getvalue()
    assert 'action or service' in said[0]
    assert topics_in(tmp_path / 'bag') == {'/worm/range': 0}


def test_a_session_needs_topics_or_all(tmp_path):
    with BagRecorder(tmp_path / 'bag') as rec:
        with pytest.raises(BagTopicError, match='name at least one topic or choose --all'):
            RecordSession(rec, ScriptedSource())


def test_run_record_stops_on_the_event_and_closes_source_and_bag(tmp_path):
    src = ScriptedSource()
    src.visible = [RANGE]
    rec = BagRecorder(tmp_path / 'bag').open()
    session = RecordSession(rec, src, ('/worm/range',))
    stop = threading.Event()
    out = io.StringIO()

    def pump() -> None:
        session.poll()  # subscribe so that the test can publish before the loop does
        for k in range(20):
            src.publish('/worm/range', 'sensor_msgs/msg/Range', k)
        stop.set()

    worker = threading.Thread(target=pump)
    worker.start()
    stats = run_record(session, stop, discovery_period=0.01, progress=out)
    worker.join()
    assert src.closed and stats.closed and stats.counts == {'/worm/range': 20}
    assert out.getvalue().rstrip().endswith('MB, 0.0 s')


def test_a_failed_write_in_a_callback_ends_the_recording_with_its_error(tmp_path):
    src = ScriptedSource()
    src.visible = [RANGE]
    rec = BagRecorder(tmp_path / 'bag').open()
    session = RecordSession(rec, src, ('/worm/range',))
    session.poll()
    src.callbacks['/worm/range']('/worm/unknown', b'', 0)  # the source misnames a topic
    with pytest.raises(BagWriteError, match='topic /worm/unknown was not added'):
        run_record(session, threading.Event(), discovery_period=0.01)
    assert src.closed and rec.stats().closed


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(('out', 'end'), [(io.StringIO, '\n'), (_Terminal, '\r')])
def test_progress_lines_overwrite_only_on_a_terminal(tmp_path, out, end):
    src = ScriptedSource()
    rec = BagRecorder(tmp_path / 'bag').open()
    session = RecordSession(rec, src, ('/worm/range',))
    stop = threading.Event()
    ticks = iter([0.0, 0.0, 2.0, 2.0, 4.0, 4.0])

    def clock() -> float:
        value = next(ticks, None)
        if value is None:
            stop.set()
            return 4.0
        return value
    stream = out()
    run_record(session, stop, discovery_period=0.0, progress=stream, clock=clock)
    progress = [chunk for chunk in stream.getvalue().splitlines(keepends=True)
                if 'msgs' in chunk]
    assert len(progress) >= 2 and all(c.endswith(end) for c in progress[:-1])
