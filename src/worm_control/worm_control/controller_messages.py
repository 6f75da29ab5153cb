"""
The controller core's outputs as ROS messages, for the controller node.

The builders import :mod:`worm_common.messages` when called (not at import), so this module
loads without a ROS runtime like the core does. ``ns`` is the node clock's time [ns] the
messages are stamped with.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from worm_common.stamps import stamp_header, stamp_ns
from worm_control.controller import ControlOutput
from worm_control.joint_trajectory import TrajectoryPoint


__all__ = ['command_msg', 'state_msg', 'trajectory_from_msg']


def _m() -> Any:
    from worm_common import messages
    return messages


def _floats(values: np.ndarray | None) -> list[float]:
    return [] if values is None else [float(v) for v in values]


def command_msg(out: ControlOutput, ns: int) -> Any:
    """``joint_commands``: positions in servo mode, efforts in torque mode, in joint order."""
    msg = _m().JointState(name=list(out.names))
    if out.mode == 'servo':
        msg.position = _floats(out.command)
    else:
        msg.effort = _floats(out.command)
    return stamp_header(msg, ns)


def state_msg(out: ControlOutput, ns: int) -> Any:
    """
    ``controller/state`` (worm_msgs/ControllerState): law, mode, output, flags, components.

    ``desired``, ``measured`` and ``error`` are the law's own: the setpoint carried to the
    measurement's stamp, the measurement, and their difference.
    """
    m = _m()
    msg = m.ControllerState(law=out.law, mode=out.mode, name=list(out.names),
                            stale=bool(out.stale), output=_floats(out.command),
                            desired=_floats(out.desired), measured=_floats(out.measured),
                            error=_floats(out.error))
    msg.components = [m.ControlComponent(name=k, values=_floats(v))
                      for k, v in out.components.items()]
    return stamp_header(msg, ns)


def trajectory_from_msg(msg: Any) -> tuple[list[str], list[TrajectoryPoint], int]:
    """trajectory_msgs/JointTrajectory as joint names, points and its stamp [ns] (0: now)."""
    points = [TrajectoryPoint(p.time_from_start.sec + p.time_from_start.nanosec * 1e-9,
                              [float(v) for v in p.positions],
                              [float(v) for v in p.velocities],
                              [float(v) for v in p.accelerations]) for p in msg.points]
    return list(msg.joint_names), points, stamp_ns(msg.header.stamp)
