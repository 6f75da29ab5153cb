"""
The ROS graph over DDS discovery.

Topics and types come from the built-in topics, node names from ``ros_discovery_info``; this
process's own ``ros_discovery_info`` publisher makes our nodes appear in ``ros2 node list``.
"""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from worm_common.type_names import normalize_type_name
from worm_dds.endpoint_info import (
    NODE_NAME_UNKNOWN,
    NODE_NAMESPACE_UNKNOWN,
    parse_type_hash,
    TopicEndpointInfo,
    TopicEndpointTypeEnum,
)
from worm_dds.errors import InterfaceError
from worm_dds.qos import (
    DurabilityPolicy,
    from_cyclone,
    HistoryPolicy,
    QoSProfile,
    to_cyclone,
)
from worm_dds.typesupport import message_class, type_hash


__all__ = ['Graph', 'NodeEntry']

_INFO_TYPE = 'rmw_dds_common/msg/ParticipantEntitiesInfo'
_ALIVE = SampleState.Any | ViewState.Any | InstanceState.Alive
_KINDS = {'pub': TopicEndpointTypeEnum.PUBLISHER, 'sub': TopicEndpointTypeEnum.SUBSCRIPTION}


class _Announced:
    """A node another participant announced: its name, namespace and endpoint GIDs."""

    def __init__(self, info: Any) -> None:
        self.name = str(info.node_name)
        self.namespace = str(info.node_namespace)
        # 16 bytes since Jazzy (earlier distributions padded the GUID to 24).
        self.gids = {bytes(g.data)[:16] for g in (*info.reader_gid_seq, *info.writer_gid_seq)}


class NodeEntry:
    """A node of this process, with the GUIDs of its readers and writers."""

    def __init__(self, namespace: str, name: str) -> None:
        self.namespace = namespace
        self.name = name
        self.readers: list[bytes] = []
        self.writers: list[bytes] = []


def _gid(guid_bytes: bytes) -> Any:
    gid_cls = message_class('rmw_dds_common/msg/Gid')
    return gid_cls(data=list(guid_bytes[:16].ljust(16, b'\0')))


class Graph:
    """Discovery data of the participant's domain, and its discovery-info publisher."""

    def __init__(self, participant: DomainParticipant) -> None:
        self._participant = participant
        self._lock = threading.Lock()
        self._nodes: list[NodeEntry] = []
        self._pubs = BuiltinDataReader(participant, BuiltinTopicDcpsPublication)
        self._subs = BuiltinDataReader(participant, BuiltinTopicDcpsSubscription)
        #: Alive endpoints by (kind, GUID), updated from what the built-in readers take.
        self._endpoints: dict[tuple[str, Any], tuple[str, str, str, Any]] = {}
        info_cls = message_class(_INFO_TYPE)
        profile = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        topic = Topic(participant, 'ros_discovery_info', info_cls)
        self._info_writer = DataWriter(participant, topic,
                                       qos=to_cyclone(profile, type_hash(_INFO_TYPE), writer=True))
        # rmw_cyclonedds reads this keyless topic with KEEP_ALL: every participant's snapshot
        # shares one instance, so a depth-1 reader would keep only the latest participant's.
        self._info_reader = DataReader(participant, topic, qos=to_cyclone(QoSProfile(
            history=HistoryPolicy.KEEP_ALL, durability=DurabilityPolicy.TRANSIENT_LOCAL),
            type_hash(_INFO_TYPE)))
        self._participants = BuiltinDataReader(participant, BuiltinTopicDcpsParticipant)
        self._participants_alive = ReadCondition(self._participants, _ALIVE)
        self._info_cls = info_cls
        self._remote: dict[bytes, list[_Announced]] = {}

    # Our own nodes -------------------------------------------------------------------------
    def add_node(self, entry: NodeEntry) -> None:
        """Register one of our nodes and publish the new snapshot."""
        with self._lock:
            self._nodes.append(entry)
        self.publish()

    def remove_node(self, entry: NodeEntry) -> None:
        """Unregister one of our nodes and publish the new snapshot."""
        with self._lock:
            if entry in self._nodes:
                self._nodes.remove(entry)
        self.publish()

    def has_node(self, entry: NodeEntry) -> bool:
        """True while ``entry`` is registered (between add_node and remove_node)."""
        with self._lock:
            return entry in self._nodes

    def publish(self) -> None:
        """Publish this participant's ParticipantEntitiesInfo (a full snapshot)."""
        node_cls = message_class('rmw_dds_common/msg/NodeEntitiesInfo')
        with self._lock:
            nodes = [node_cls(node_namespace=n.namespace, node_name=n.name,
                              reader_gid_seq=[_gid(g) for g in n.readers],
                              writer_gid_seq=[_gid(g) for g in n.writers]) for n in self._nodes]
        info = self._info_cls(gid=_gid(self._participant.get_guid().bytes),
                              node_entities_info_seq=nodes)
        self._info_writer.write(info)

    # Queries -------------------------------------------------------------------------------
    def endpoints(self) -> list[tuple[str, str, str, Any]]:
        """Alive endpoints as (kind 'pub'|'sub', DDS topic name, DDS type name, sample)."""
        with self._lock:
            self._take_discovery()
            return list(self._endpoints.values())

    def _take_discovery(self) -> None:
        """Fold new discovery samples into the cache: only what changed is converted."""
        for kind, reader in (('pub', self._pubs), ('sub', self._subs)):
            for sample in reader.take(N=100000):
                key = (kind, sample.key)
                name = getattr(sample, 'topic_name', None)
                if sample.sample_info.instance_state == InstanceState.Alive and name is not None:
                    self._endpoints[key] = (kind, name, sample.type_name, sample)
                else:
                    self._endpoints.pop(key, None)

    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        """ROS topics (``rt`` names) with their ROS type names, sorted, as rclpy returns them."""
        found: dict[str, set[str]] = {}
        for _kind, name, type_name, _sample in self.endpoints():
            if not name.startswith('rt/'):
                continue
            found.setdefault(name[2:], set()).add(_demangled(type_name))
        return sorted((name, sorted(types)) for name, types in found.items())

    def count(self, kind: str, fq_name: str) -> int:
        """Number of alive publishers ('pub') or subscriptions ('sub') on ROS topic fq_name."""
        wanted = 'rt' + fq_name
        return sum(1 for k, name, _t, _s in self.endpoints() if k == kind and name == wanted)

    def endpoints_info(self, kind: str, dds_topic: str,
                       demangle: bool = True) -> list[TopicEndpointInfo]:
        """Alive publishers ('pub') or subscriptions ('sub') on DDS topic ``dds_topic``.

        As rmw_dds_common's graph cache: the owning node from ``ros_discovery_info`` (or
        ``_NODE_NAME_UNKNOWN_``), the ROS type name if ``demangle`` (else the DDS one), the
        USER_DATA type hash, the 16-byte GUID and the offered or requested QoS.
        """
        owners = self._owners()
        found = []
        for k, name, type_name, sample in self.endpoints():
            if k != kind or name != dds_topic:
                continue
            gid = sample.key.bytes
            node = owners.get(gid, (NODE_NAME_UNKNOWN, NODE_NAMESPACE_UNKNOWN))
            user_data = sample.qos[Policy.Userdata]
            found.append(TopicEndpointInfo(
                node_name=node[0], node_namespace=node[1],
                topic_type=_demangled(type_name) if demangle else type_name,
                topic_type_hash=parse_type_hash(None if user_data is None else user_data.data),
                endpoint_type=_KINDS[kind], endpoint_gid=list(gid),
                qos_profile=from_cyclone(sample.qos)))
        return found

    def _take_announcements(self) -> None:
        for sample in self._info_reader.take(N=100000):
            if sample.sample_info.valid_data:
                self._remote[bytes(sample.gid.data)] = [
                    _Announced(n) for n in sample.node_entities_info_seq]

    def _alive_participants(self) -> set[bytes]:
        return {p.key.bytes for p in self._participants.read(
            N=100000, condition=self._participants_alive) if hasattr(p, 'key')}

    def _owners(self) -> dict[bytes, tuple[str, str]]:
        """(node name, namespace) by endpoint GID, of every announced node and ours."""
        self._take_announcements()
        alive = self._alive_participants()
        owners = {gid: (node.name, node.namespace) for key, nodes in self._remote.items()
                  if key in alive for node in nodes for gid in node.gids}
        with self._lock:
            for entry in self._nodes:
                owners.update((g, (entry.name, entry.namespace))
                              for g in (*entry.readers, *entry.writers))
        return owners

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """Every node announced on ros_discovery_info in the domain, ours included."""
        self._take_announcements()
        alive = self._alive_participants()
        names = {(node.name, node.namespace) for key, nodes in self._remote.items()
                 if key in alive for node in nodes}
        with self._lock:
            names.update((n.name, n.namespace) for n in self._nodes)
        return sorted(names)


def _demangled(type_name: str) -> str:
    """The ROS name of a DDS type name; a non-ROS type keeps its DDS name (rmw's demangle)."""
    try:
        return normalize_type_name(type_name)
    except InterfaceError:
        return type_name
