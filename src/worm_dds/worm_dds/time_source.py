"""``use_sim_time`` and ``/clock`` for a node's ROS clock, as rclpy's TimeSource does them."""

from __future__ import annotations

from typing import Any

from worm_dds.parameter import SetParametersResult
from worm_dds.qos import QoSProfile, ReliabilityPolicy
from worm_dds.time import Time
from worm_dds.typesupport import message_class


__all__ = ['TimeSource']


class TimeSource:
    """Declares ``use_sim_time`` on ``node``; while it is true, ``/clock`` sets its clock."""

    def __init__(self, node: Any) -> None:
        self._node = node
        self._clock = node.get_clock()
        self._subscription: Any = None
        if not node.has_parameter('use_sim_time'):
            node.declare_parameter('use_sim_time', False)
        self._set_sim_time(bool(node.get_parameter('use_sim_time').value))
        node.add_on_set_parameters_callback(self._on_parameters)

    def _on_parameters(self, params: list[Any]) -> Any:
        for p in params:
            if p.name == 'use_sim_time':
                if not isinstance(p.value, bool):
                    return SetParametersResult(successful=False,
                                               reason='use_sim_time parameter must be a boolean')
                self._set_sim_time(p.value)
        return SetParametersResult(successful=True)

    def _set_sim_time(self, enabled: bool) -> None:
        if enabled and self._subscription is None:
            self._subscription = self._node.create_subscription(
                message_class('rosgraph_msgs/msg/Clock'), '/clock', self._on_clock,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        elif not enabled and self._subscription is not None:
            self._node.destroy_subscription(self._subscription)
            self._subscription = None
        self._clock._set_ros_time_is_active(enabled)

    def _on_clock(self, msg: Any) -> None:
        self._clock.set_ros_time_override(Time.from_msg(msg.clock))
