"""
worm_bag: rosbag2 bags without ROS.

Record (``BagRecorder``, fed serialized messages by a ``MessageSource``) into bags that
``ros2 bag info`` and ``ros2 bag play`` accept, and compare hardware and twin runs
(``worm bag compare``).
"""

# worm_common first: its start-up guard (worm_common.startup) must be set before the heavy
# imports below, so that a signal while they run ends ``record`` without a traceback.
import worm_common  # noqa: F401


# isort: split
from worm_bag.qos import DEFAULT_QOS, QosProfile, SENSOR_DATA_QOS
from worm_bag.recorder import BagRecorder, format_progress, RecorderStats


__all__ = ['BagRecorder', 'DEFAULT_QOS', 'QosProfile', 'RecorderStats', 'SENSOR_DATA_QOS',
           'format_progress']
