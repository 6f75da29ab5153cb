"""What ``worm topic info`` prints of each endpoint without ``-v``, and its two-systems note."""

from __future__ import annotations

from worm_cli.verbs.topic import endpoint_line, participants_note
from worm_dds.endpoint_info import TopicEndpointInfo, TopicEndpointTypeEnum
from worm_dds.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def _info(name: str, namespace: str, participant: int, entity: int = 1,
          qos: QoSProfile | None = None) -> TopicEndpointInfo:
    return TopicEndpointInfo(
        node_name=name, node_namespace=namespace, topic_type='sensor_msgs/msg/JointState',
        endpoint_type=TopicEndpointTypeEnum.PUBLISHER,
        endpoint_gid=[1, 16, participant, *([0] * 9), 0, 0, 0, entity],
        qos_profile=qos or QoSProfile(depth=10))


def test_an_endpoint_line_names_the_node_the_type_and_the_qos() -> None:
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    assert endpoint_line(_info('talker', '/worm', 1, qos=latched)) == (
        '/worm/talker [sensor_msgs/msg/JointState] BEST_EFFORT, TRANSIENT_LOCAL, KEEP_LAST (1)')
    assert endpoint_line(_info('talker', '/', 1)) == (
        '/talker [sensor_msgs/msg/JointState] RELIABLE, VOLATILE, KEEP_LAST (10)')


def test_an_unknown_history_and_an_unannounced_node_are_shown_as_they_are() -> None:
    remote = QoSProfile(depth=0, history=HistoryPolicy.UNKNOWN)
    line = endpoint_line(_info('_NODE_NAME_UNKNOWN_', '_NODE_NAMESPACE_UNKNOWN_', 1, qos=remote))
    assert line == '_NODE_NAME_UNKNOWN_ [sensor_msgs/msg/JointState] RELIABLE, VOLATILE'


def test_one_node_name_in_two_participants_is_noted() -> None:
    infos = [_info('controller', '/worm', 1), _info('controller', '/worm', 2),
             _info('planner', '/worm', 1)]
    assert participants_note(infos, 'publishers') == (
        'note: publishers of the same node name in more than one participant '
        '(/worm/controller in 2): more than one system runs in this domain?')


def test_two_endpoints_of_one_node_in_one_participant_are_no_second_system() -> None:
    assert participants_note([_info('talker', '/', 1, 1), _info('talker', '/', 1, 2)],
                             'publishers') is None
