"""
Message classes for node code, the same names on both backends.

Under rclpy these are the rosidl-generated classes (``sensor_msgs.msg.JointState`` ...); under the
DDS backend they are generated from the same definitions (Jazzy's, and worm_msgs' .msg files).
``get(type_name)`` returns any message class by its ``pkg/msg/Name``.
"""

from __future__ import annotations

import importlib
from typing import Any

from worm_common import ros
from worm_common.type_names import normalize_type_name


__all__ = ['CLASSES', 'diagnostic_level', 'get']

#: Flat names available as attributes of this module.
CLASSES = {
    'Header': 'std_msgs/msg/Header',
    'Time': 'builtin_interfaces/msg/Time',
    'JointState': 'sensor_msgs/msg/JointState',
    'Range': 'sensor_msgs/msg/Range',
    'Odometry': 'nav_msgs/msg/Odometry',
    'Pose': 'geometry_msgs/msg/Pose',
    'Point': 'geometry_msgs/msg/Point',
    'Quaternion': 'geometry_msgs/msg/Quaternion',
    'Twist': 'geometry_msgs/msg/Twist',
    'Vector3': 'geometry_msgs/msg/Vector3',
    'Transform': 'geometry_msgs/msg/Transform',
    'TransformStamped': 'geometry_msgs/msg/TransformStamped',
    'TFMessage': 'tf2_msgs/msg/TFMessage',
    'DiagnosticArray': 'diagnostic_msgs/msg/DiagnosticArray',
    'DiagnosticStatus': 'diagnostic_msgs/msg/DiagnosticStatus',
    'KeyValue': 'diagnostic_msgs/msg/KeyValue',
    'Clock': 'rosgraph_msgs/msg/Clock',
    'String': 'std_msgs/msg/String',
    'JointTrajectory': 'trajectory_msgs/msg/JointTrajectory',
    'JointTrajectoryPoint': 'trajectory_msgs/msg/JointTrajectoryPoint',
    'SetBool': 'std_srvs/srv/SetBool',
    'Trigger': 'std_srvs/srv/Trigger',
    'ControlComponent': 'worm_msgs/msg/ControlComponent',
    'ControllerState': 'worm_msgs/msg/ControllerState',
    'GaitCommand': 'worm_msgs/msg/GaitCommand',
    'GaitStatus': 'worm_msgs/msg/GaitStatus',
    'ServoState': 'worm_msgs/msg/ServoState',
    'ServoStates': 'worm_msgs/msg/ServoStates',
    'TwinDivergence': 'worm_msgs/msg/TwinDivergence',
}


def get(type_name: str) -> Any:
    """
    The message class of ``pkg/msg/Name`` (or ``pkg/Name``) on the active backend.

    A service type ``pkg/srv/Name`` gives its class with ``Request`` and ``Response``.
    """
    name = normalize_type_name(type_name)
    if ros.BACKEND == 'rclpy':
        pkg, kind, base = name.split('/')
        return getattr(importlib.import_module(f'{pkg}.{kind}'), base)
    from worm_dds.typesupport import message_class, service_class
    return service_class(name) if name.split('/')[1] == 'srv' else message_class(name)


def diagnostic_level(level: int) -> Any:
    """A DiagnosticStatus.level value (rclpy's field is ``bytes``; the DDS backend's an int)."""
    return bytes([level]) if ros.BACKEND == 'rclpy' else int(level)


def __getattr__(name: str) -> Any:
    try:
        return get(CLASSES[name])
    except KeyError:
        raise AttributeError(f'worm_common.messages has no message {name!r}') from None
