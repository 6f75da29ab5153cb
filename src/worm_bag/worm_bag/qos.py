"""QoS profiles as a recorder stores them (offered_qos_profiles of rosbag2 metadata)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)


__all__ = ['QosProfile', 'DEFAULT_QOS', 'SENSOR_DATA_QOS', 'INFINITE']

#: rmw's "infinite" duration as Jazzy's metadata writes it (sec, nsec).
INFINITE = (9223372036, 854775807)

_NAMES: dict[str, dict[str, Any]] = {
    'history': {'keep_last': QosHistory.KEEP_LAST, 'keep_all': QosHistory.KEEP_ALL,
                'system_default': QosHistory.SYSTEM_DEFAULT},
    'reliability': {'reliable': QosReliability.RELIABLE,
                    'best_effort': QosReliability.BEST_EFFORT,
                    'system_default': QosReliability.SYSTEM_DEFAULT},
    'durability': {'volatile': QosDurability.VOLATILE,
                   'transient_local': QosDurability.TRANSIENT_LOCAL,
                   'system_default': QosDurability.SYSTEM_DEFAULT},
    'liveliness': {'automatic': QosLiveliness.AUTOMATIC,
                   'manual_by_topic': QosLiveliness.MANUAL_BY_TOPIC,
                   'system_default': QosLiveliness.SYSTEM_DEFAULT},
}


@dataclass(frozen=True)
class QosProfile:
    """
    One offered QoS profile, with rmw's policy names (``reliable``, ``transient_local``, ...).

    Durations are (sec, nsec); ``INFINITE`` is rmw's default for deadline, lifespan and lease.
    """

    history: str = 'keep_last'
    depth: int = 10
    reliability: str = 'reliable'
    durability: str = 'volatile'
    liveliness: str = 'automatic'
    deadline: tuple[int, int] = INFINITE
    lifespan: tuple[int, int] = INFINITE
    liveliness_lease_duration: tuple[int, int] = INFINITE
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for policy, names in _NAMES.items():
            value = getattr(self, policy)
            if value not in names:
                raise ValueError(
                    f'QoS {policy} {value!r} is not one of {", ".join(sorted(names))}')
        if self.depth < 0:
            raise ValueError(f'QoS depth {self.depth} must be >= 0')

    def to_rosbags(self) -> Qos:
        """The rosbags ``Qos`` the writer serialises."""
        return Qos(
            _NAMES['history'][self.history], self.depth,
            _NAMES['reliability'][self.reliability], _NAMES['durability'][self.durability],
            QosTime(*self.deadline), QosTime(*self.lifespan),
            _NAMES['liveliness'][self.liveliness], QosTime(*self.liveliness_lease_duration),
            self.avoid_ros_namespace_conventions)


#: ROS defaults: reliable, volatile, keep last 10.
DEFAULT_QOS = QosProfile()
#: rclpy's qos_profile_sensor_data: best effort, keep last 5.
SENSOR_DATA_QOS = QosProfile(depth=5, reliability='best_effort')
