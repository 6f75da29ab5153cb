"""
worm_dds: a ROS 2 (Jazzy) compatible node runtime over Cyclone DDS, for where rclpy is missing.

Nodes do not import it: ``worm_common.ros`` picks rclpy or this runtime (docs/runtime.md).
``rclpy_api`` has rclpy's module-level functions, ``node`` its Node; ``names``, ``rosargs`` and
``paramfile`` are ROS 2's name, ``--ros-args`` and parameter-file rules; ``typestore`` the message
definitions (served to the bag tools too). Importing this package imports nothing else: only the
modules that talk DDS import cyclonedds.
"""
