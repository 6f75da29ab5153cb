"""The DDS backend's graph queries with rclpy's API: get_publishers/subscriptions_info_by_topic."""

from __future__ import annotations

from collections.abc import Callable

from worm_dds.endpoint_info import parse_type_hash, TopicEndpointTypeEnum, TypeHash
from worm_dds.node import Node
from worm_dds.qos import (
    DurabilityPolicy,
    from_cyclone,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
    to_cyclone,
)
from worm_dds.typesupport import message_class, type_hash


NodeFactory = Callable[..., Node]


def _wait(node: Node, ready: Callable[[], bool]) -> None:
    assert node.context.wait_for(ready, 10.0), 'the graph did not show the endpoint in 10 s'


def test_publishers_info_names_node_type_hash_gid_and_offered_qos(node_factory: NodeFactory,
                                                                  ) -> None:
    talker = node_factory('talker', namespace='/worm')
    string = message_class('std_msgs/msg/String')
    offered = QoSProfile(depth=3, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = talker.create_publisher(string, 'chatter', offered)
    probe = node_factory('probe')
    _wait(probe, lambda: bool(probe.get_publishers_info_by_topic('/worm/chatter')))
    [info] = probe.get_publishers_info_by_topic('/worm/chatter')
    assert (info.node_name, info.node_namespace) == ('talker', '/worm')
    assert info.topic_type == 'std_msgs/msg/String'
    assert str(info.topic_type_hash) == type_hash('std_msgs/msg/String')
    assert info.endpoint_type == TopicEndpointTypeEnum.PUBLISHER
    assert bytes(info.endpoint_gid) == pub.guid and len(info.endpoint_gid) == 16
    qos = info.qos_profile
    assert (qos.history, qos.depth) == (HistoryPolicy.KEEP_LAST, 3)
    assert qos.reliability == ReliabilityPolicy.BEST_EFFORT
    assert qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert qos.liveliness == LivelinessPolicy.AUTOMATIC
    assert 'Endpoint type: PUBLISHER' in str(info) and 'KEEP_LAST (3)' in str(info)
    assert probe.get_subscriptions_info_by_topic('/worm/chatter') == []


def test_topic_names_resolve_as_rclpy_and_no_mangle_takes_dds_names(node_factory: NodeFactory,
                                                                    ) -> None:
    talker = node_factory('talker', namespace='/worm')
    string = message_class('std_msgs/msg/String')
    talker.create_publisher(string, 'chatter', 10)
    _wait(talker, lambda: bool(talker.get_publishers_info_by_topic('chatter')))
    # Relative to the asking node's namespace; remapped by its rules.
    assert len(talker.get_publishers_info_by_topic('chatter')) == 1
    remapped = node_factory('other', cli_args=['--ros-args', '-r', '/talk:=/worm/chatter'])
    assert len(remapped.get_publishers_info_by_topic('/talk')) == 1
    assert talker.get_publishers_info_by_topic('/chatter') == []
    [raw] = talker.get_publishers_info_by_topic('rt/worm/chatter', no_mangle=True)
    assert raw.topic_type == 'std_msgs::msg::dds_::String_'
    assert talker.get_publishers_info_by_topic('/worm/chatter', no_mangle=True) == []


def test_subscriptions_info_reports_requested_qos(node_factory: NodeFactory) -> None:
    listener = node_factory('listener')
    string = message_class('std_msgs/msg/String')
    sub = listener.create_subscription(string, '/chatter', lambda msg: None, QoSProfile(
        history=HistoryPolicy.KEEP_ALL))
    _wait(listener, lambda: bool(listener.get_subscriptions_info_by_topic('/chatter')))
    [info] = listener.get_subscriptions_info_by_topic('/chatter')
    assert info.node_name == 'listener' and info.node_namespace == '/'
    assert info.endpoint_type == TopicEndpointTypeEnum.SUBSCRIPTION
    assert bytes(info.endpoint_gid) == sub.guid
    assert (info.qos_profile.history, info.qos_profile.depth) == (HistoryPolicy.KEEP_ALL, 0)
    assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert info.qos_profile.durability == DurabilityPolicy.VOLATILE


def test_cyclone_qos_maps_back_to_the_profile_rmw_reports() -> None:
    for profile in (QoSProfile(depth=7),
                    QoSProfile(history=HistoryPolicy.KEEP_ALL,
                               reliability=ReliabilityPolicy.BEST_EFFORT,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)):
        back = from_cyclone(to_cyclone(profile, writer=True))
        assert (back.history, back.reliability, back.durability) == (
            profile.history, profile.reliability, profile.durability)
        assert back.depth == (0 if profile.history == HistoryPolicy.KEEP_ALL else profile.depth)
    from cyclonedds.qos import Policy, Qos
    empty = from_cyclone(Qos())
    assert (empty.history, empty.depth) == (HistoryPolicy.UNKNOWN, 0)
    assert empty.reliability == ReliabilityPolicy.UNKNOWN
    assert from_cyclone(Qos(Policy.Durability.Persistent)).durability == DurabilityPolicy.UNKNOWN


def test_type_hash_parses_from_user_data_as_rmw_writes_it() -> None:
    digest = 'ab' * 32
    found = parse_type_hash(f'enclave=/;typehash=RIHS01_{digest};'.encode())
    assert found == TypeHash(1, bytes.fromhex(digest))
    assert str(found) == f'RIHS01_{digest}'
    assert parse_type_hash(None) == TypeHash(0, bytes(32))
    assert str(parse_type_hash(b'typehash=RIHS01_zz;')) == 'INVALID'
