"""The recorder's ROS source (worm_bag.runtime_source) when its subscription thread fails."""

from __future__ import annotations

import sys

from tests.support import ProcessGroup


SCRIPT = '''
from worm_bag.errors import BagError
from worm_bag.runtime_source import RuntimeSource
from worm_common import messages, ros
from worm_common.dds.context import get_default_context

source = RuntimeSource('recorder')
node = ros.Node('talker')
pub = node.create_publisher(messages.JointState, '/boom', 10)
context = get_default_context()
found = []
assert context.wait_for(lambda: found.extend(t for t in source.topics() if t.name == '/boom')
                        or found, 20), 'no /boom'


def fail(topic, data, stamp):
    raise ValueError('a callback failed')


source.subscribe(found[0], fail)
assert context.wait_for(lambda: pub.get_subscription_count() > 0, 20, (pub._writer,))
pub.publish(messages.JointState(name=['joint_1'], position=[0.0]))
failure = []


def failed():
    try:
        source.topics()
    except BagError as err:
        failure.append(err)
    return bool(failure)


context.wait_for(failed, 5)
print('failure:', failure[0] if failure else 'none: the recorder went on without a word')
source.close()
node.destroy_node()
'''


def test_a_failed_subscription_thread_stops_the_recording_with_its_reason(
        procs: ProcessGroup) -> None:
    proc = procs.start('source', [sys.executable, '-c', SCRIPT])
    line = proc.wait_for(r'^failure: ', timeout=40).string
    assert 'recording stopped: the subscription thread failed: ValueError: a callback failed' \
        in line, proc.output
    assert proc.wait() == 0, proc.output
