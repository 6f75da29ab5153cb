"""
worm_bag: rosbag2 bags without ROS.

Record (``BagRecorder``, fed serialized messages by a ``MessageSource``) into bags that
``ros2 bag info`` and ``ros2 bag play`` accept, and compare hardware and twin runs
(``worm bag compare``).
"""

from worm_bag.qos import DEFAULT_QOS, QosProfile, SENSOR_DATA_QOS
from worm_bag.recorder import BagRecorder, format_progress, RecorderStats


__all__ = ['BagRecorder', 'DEFAULT_QOS', 'QosProfile', 'RecorderStats', 'SENSOR_DATA_QOS',
           'format_progress']
