"""
Topic endpoint information with rclpy's API (rclpy.topic_endpoint_info, rclpy.type_hash).

``Node.get_publishers_info_by_topic`` and ``get_subscriptions_info_by_topic`` return
``TopicEndpointInfo`` records: the endpoint's node, type, type hash, kind, GID and QoS profile,
as rmw_dds_common's graph cache reports them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

from worm_dds.qos import HistoryPolicy, QoSProfile


__all__ = ['TopicEndpointInfo', 'TopicEndpointTypeEnum', 'TypeHash', 'parse_type_hash']

#: rmw_dds_common's names of an endpoint whose node is not (yet) announced.
NODE_NAME_UNKNOWN = '_NODE_NAME_UNKNOWN_'
NODE_NAMESPACE_UNKNOWN = '_NODE_NAMESPACE_UNKNOWN_'
_TYPE_HASH_SIZE = 32


class TopicEndpointTypeEnum(IntEnum):
    """rmw_endpoint_type_e."""

    INVALID = 0
    PUBLISHER = 1
    SUBSCRIPTION = 2


@dataclass
class TypeHash:
    """A message type's hash (rosidl_type_hash_t); version 1 is RIHS01."""

    version: int = -1
    value: bytes = bytes(_TYPE_HASH_SIZE)

    def __str__(self) -> str:
        if self.version <= 0 or len(self.value) != _TYPE_HASH_SIZE:
            return 'INVALID'
        return f'RIHS{self.version:02}_{self.value.hex()}'


def parse_type_hash(user_data: bytes | None) -> TypeHash:
    """The ``typehash=RIHS01_<hex>;`` of an endpoint's USER_DATA; a zero hash without one."""
    text = (user_data or b'').decode('utf-8', 'replace')
    for item in text.split(';'):
        key, _, value = item.partition('=')
        version, _, digits = value.partition('_')
        if key != 'typehash' or not version.startswith('RIHS'):
            continue
        try:
            return TypeHash(int(version[4:]), bytes.fromhex(digits))
        except ValueError:
            break
    return TypeHash(0, bytes(_TYPE_HASH_SIZE))


@dataclass
class TopicEndpointInfo:
    """Information on one topic endpoint (a publisher or a subscription)."""

    node_name: str = ''
    node_namespace: str = ''
    topic_type: str = ''
    topic_type_hash: TypeHash = field(default_factory=TypeHash)
    endpoint_type: TopicEndpointTypeEnum = TopicEndpointTypeEnum.INVALID
    endpoint_gid: list[int] = field(default_factory=list)
    qos_profile: QoSProfile = field(
        default_factory=lambda: QoSProfile(history=HistoryPolicy.UNKNOWN))

    def __str__(self) -> str:
        """The text ``ros2 topic info --verbose`` prints for one endpoint."""
        qos = self.qos_profile
        gid = '.'.join(format(x, '02x') for x in self.endpoint_gid)
        history = (qos.history.name if qos.history != HistoryPolicy.KEEP_LAST
                   else f'{qos.history.name} ({qos.depth})')
        return '\n'.join([
            f'Node name: {self.node_name}',
            f'Node namespace: {self.node_namespace}',
            f'Topic type: {self.topic_type}',
            f'Topic type hash: {self.topic_type_hash}',
            f'Endpoint type: {self.endpoint_type.name}',
            f'GID: {gid}',
            'QoS profile:',
            f'  Reliability: {qos.reliability.name}',
            f'  History (Depth): {history}',
            f'  Durability: {qos.durability.name}',
            f'  Liveliness: {qos.liveliness.name}',
        ])
