"""The spellings of a ROS 2 message type name: ``pkg/msg/Name``, ``pkg/Name`` and the DDS one."""

from __future__ import annotations

from worm_common.errors import InterfaceError


__all__ = ['normalize_type_name']


def normalize_type_name(name: str) -> str:
    """
    Return the canonical ``pkg/msg/Name`` for ``pkg/msg/Name``, ``pkg/Name`` or the DDS name.

    >>> normalize_type_name('sensor_msgs::msg::dds_::JointState_')
    'sensor_msgs/msg/JointState'
    """
    if '::' in name:
        parts = name.split('::')
        if len(parts) == 4 and parts[2] == 'dds_' and parts[3].endswith('_'):
            return f'{parts[0]}/{parts[1]}/{parts[3][:-1]}'
        raise InterfaceError(f'not a ROS 2 DDS type name: {name!r}')
    parts = name.split('/')
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    if len(parts) == 3:
        return name
    raise InterfaceError(f'not a ROS 2 type name: {name!r} (expected pkg/msg/Name)')
