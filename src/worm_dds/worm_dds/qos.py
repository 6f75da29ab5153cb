"""
QoS profiles with rclpy's names, mapped to Cyclone DDS QoS as rmw_cyclonedds maps them.

rmw sets, whatever the profile: reliable max blocking time infinite, no autodispose of unregistered
instances, a durability-service history equal to the profile's history for transient-local
writers, automatic liveliness, XCDR1 data representation, and USER_DATA ``typehash=...;``.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any

from cyclonedds.qos import Policy, Qos
from cyclonedds.util import duration


__all__ = [
    'DurabilityPolicy', 'HistoryPolicy', 'LivelinessPolicy', 'QoSProfile', 'ReliabilityPolicy',
    'qos_profile_parameter_events', 'qos_profile_parameters', 'qos_profile_sensor_data',
    'qos_profile_services_default', 'qos_profile_system_default', 'from_cyclone', 'to_cyclone',
]


class HistoryPolicy(IntEnum):
    """rmw_qos_history_policy_e."""

    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3


class ReliabilityPolicy(IntEnum):
    """rmw_qos_reliability_policy_e."""

    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class DurabilityPolicy(IntEnum):
    """rmw_qos_durability_policy_e."""

    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class LivelinessPolicy(IntEnum):
    """rmw_qos_liveliness_policy_e."""

    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5


class QoSProfile:
    """A QoS profile; unspecified policies take the values of rmw's default profile."""

    __slots__ = ('history', 'depth', 'reliability', 'durability', 'liveliness',
                 'avoid_ros_namespace_conventions')

    def __init__(self, **kwargs: Any) -> None:
        unknown = set(kwargs) - set(self.__slots__) - {
            'deadline', 'lifespan', 'liveliness_lease_duration'}
        if unknown:
            raise TypeError(f'Invalid QoSProfile argument(s): {", ".join(sorted(unknown))}')
        if 'history' not in kwargs:
            if 'depth' not in kwargs:
                raise ValueError('History and/or depth settings are required.')
            kwargs['history'] = HistoryPolicy.KEEP_LAST
        self.history = HistoryPolicy(kwargs['history'])
        depth = int(kwargs.get('depth', 0))
        if self.history == HistoryPolicy.KEEP_LAST and depth <= 0:
            raise ValueError("A zero depth with KEEP_LAST doesn't make sense; no data could be "
                             'stored. This will be interpreted as SYSTEM_DEFAULT')
        self.depth = depth
        self.reliability = ReliabilityPolicy(kwargs.get('reliability',
                                                        ReliabilityPolicy.RELIABLE))
        self.durability = DurabilityPolicy(kwargs.get('durability', DurabilityPolicy.VOLATILE))
        self.liveliness = LivelinessPolicy(kwargs.get('liveliness',
                                                      LivelinessPolicy.SYSTEM_DEFAULT))
        self.avoid_ros_namespace_conventions = bool(
            kwargs.get('avoid_ros_namespace_conventions', False))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, QoSProfile):
            return NotImplemented
        return all(getattr(self, s) == getattr(other, s) for s in self.__slots__)

    def __repr__(self) -> str:
        return ('QoSProfile(' + ', '.join(f'{s}={getattr(self, s)!r}' for s in self.__slots__)
                + ')')


def as_profile(qos: QoSProfile | int) -> QoSProfile:
    """Rclpy accepts a depth where a profile is expected: KEEP_LAST of that depth."""
    if isinstance(qos, QoSProfile):
        return qos
    if isinstance(qos, int) and not isinstance(qos, bool):
        return QoSProfile(depth=qos)
    raise TypeError(f'Expected QoSProfile or int, but received {type(qos)!r}')


qos_profile_system_default = QoSProfile(
    history=HistoryPolicy.SYSTEM_DEFAULT, reliability=ReliabilityPolicy.SYSTEM_DEFAULT,
    durability=DurabilityPolicy.SYSTEM_DEFAULT)
qos_profile_sensor_data = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
qos_profile_services_default = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10)
qos_profile_parameters = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000)
qos_profile_parameter_events = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000)


def to_cyclone(profile: QoSProfile, type_hash: str | None = None, *,
               writer: bool = False, user_data: str = '') -> Qos:
    """The Cyclone DDS QoS rmw_cyclonedds uses for ``profile`` (reader or writer side)."""
    policies: list[Any] = []
    if profile.history == HistoryPolicy.KEEP_ALL:
        history = Policy.History.KeepAll
    elif profile.history == HistoryPolicy.KEEP_LAST:
        history = Policy.History.KeepLast(profile.depth)
    else:
        history = Policy.History.KeepLast(max(profile.depth, 1))
    policies.append(history)
    if profile.reliability == ReliabilityPolicy.BEST_EFFORT:
        policies.append(Policy.Reliability.BestEffort)
    else:
        policies.append(Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True)))
    if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        policies.append(Policy.Durability.TransientLocal)
        if writer:
            depth = profile.depth if profile.history != HistoryPolicy.KEEP_ALL else -1
            policies.append(Policy.DurabilityService(
                cleanup_delay=0, history=history, max_samples=-1, max_instances=-1,
                max_samples_per_instance=-1 if depth < 0 else -1))
    else:
        policies.append(Policy.Durability.Volatile)
    policies.append(Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)))
    policies.append(Policy.DataRepresentation(use_cdrv0_representation=True))
    if writer:
        policies.append(Policy.WriterDataLifecycle(autodispose=False))
    text = user_data + (f'typehash={type_hash};' if type_hash else '')
    if text:
        policies.append(Policy.Userdata(text.encode()))
    return Qos(*policies)


def from_cyclone(qos: Qos) -> QoSProfile:
    """The profile of a discovered endpoint's Cyclone QoS, as rmw_cyclonedds reads it back.

    A policy the discovery data lacks, or one rmw has no name for (transient or persistent
    durability, liveliness by participant), is UNKNOWN; keep-all has depth 0.
    """
    history, depth = HistoryPolicy.UNKNOWN, 0
    found = qos[Policy.History]
    if found == Policy.History.KeepAll:
        history = HistoryPolicy.KEEP_ALL
    elif isinstance(found, Policy.History.KeepLast):
        history, depth = HistoryPolicy.KEEP_LAST, int(found.depth)
    reliability = ReliabilityPolicy.UNKNOWN
    found = qos[Policy.Reliability]
    if found == Policy.Reliability.BestEffort:
        reliability = ReliabilityPolicy.BEST_EFFORT
    elif isinstance(found, Policy.Reliability.Reliable):
        reliability = ReliabilityPolicy.RELIABLE
    durability = DurabilityPolicy.UNKNOWN
    found = qos[Policy.Durability]
    if found == Policy.Durability.Volatile:
        durability = DurabilityPolicy.VOLATILE
    elif found == Policy.Durability.TransientLocal:
        durability = DurabilityPolicy.TRANSIENT_LOCAL
    liveliness = LivelinessPolicy.UNKNOWN
    found = qos[Policy.Liveliness]
    if isinstance(found, Policy.Liveliness.Automatic):
        liveliness = LivelinessPolicy.AUTOMATIC
    elif isinstance(found, Policy.Liveliness.ManualByTopic):
        liveliness = LivelinessPolicy.MANUAL_BY_TOPIC
    return QoSProfile(history=history, depth=depth, reliability=reliability,
                      durability=durability, liveliness=liveliness)
