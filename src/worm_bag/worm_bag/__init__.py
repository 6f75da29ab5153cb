"""
worm_bag: rosbag2 bags without ROS.

Record (``worm_bag.recorder.BagRecorder``, fed serialized messages by a ``MessageSource``) into
bags that ``ros2 bag info`` and ``ros2 bag play`` accept, and compare hardware and twin runs
(``worm bag compare``). Importing the package imports none of its modules.
"""
