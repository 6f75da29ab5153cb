"""Cyclone configuration, domain id and QoS mapping as rmw_cyclonedds does them."""

from __future__ import annotations

from cyclonedds.qos import Policy
import pytest

from worm_dds.config import (
    cyclone_config,
    discovery_options,
    DiscoveryOptions,
    domain_id_from_env,
)
from worm_dds.errors import RuntimeBackendError
from worm_dds.qos import (
    DurabilityPolicy,
    qos_profile_sensor_data,
    QoSProfile,
    ReliabilityPolicy,
    to_cyclone,
)


def test_unset_discovery_range_is_subnet_and_localhost_only_is_honoured() -> None:
    assert discovery_options({}).automatic_discovery_range == 'SUBNET'
    assert discovery_options({'ROS_LOCALHOST_ONLY': '1'}).automatic_discovery_range == \
        'LOCALHOST'
    assert discovery_options({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'bogus'}) \
        .automatic_discovery_range == 'LOCALHOST'


def test_localhost_range_disables_multicast_and_adds_localhost_peer() -> None:
    opts = discovery_options({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                              'ROS_STATIC_PEERS': '10.0.0.2; robot.local'})
    xml = cyclone_config(opts, {'CYCLONEDDS_URI': '<X/>'})
    assert '<AllowMulticast>false</AllowMulticast>' in xml
    assert '<Peer address="localhost"/><Peer address="10.0.0.2"/>' \
           '<Peer address="robot.local"/>' in xml
    assert '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>' in xml
    assert xml.endswith(',<X/>')


def test_off_range_uses_a_private_tag_and_system_default_adds_nothing() -> None:
    assert '<Tag>ros_discovery_off_' in cyclone_config(DiscoveryOptions('OFF'), {})
    assert cyclone_config(DiscoveryOptions('SYSTEM_DEFAULT'), {'CYCLONEDDS_URI': 'u'}) == 'u'


@pytest.mark.parametrize('text', ['abc', '300', '-1'])
def test_bad_domain_id_names_the_value(text: str) -> None:
    with pytest.raises(RuntimeBackendError, match=f'ROS_DOMAIN_ID.*{text}'):
        domain_id_from_env({'ROS_DOMAIN_ID': text})


def test_default_profile_maps_to_reliable_volatile_keep_last() -> None:
    qos = to_cyclone(QoSProfile(depth=10), 'RIHS01_x', writer=True)
    assert qos[Policy.History] == Policy.History.KeepLast(10)
    assert isinstance(qos[Policy.Reliability], Policy.Reliability.Reliable)
    assert qos[Policy.Durability] == Policy.Durability.Volatile
    assert qos[Policy.WriterDataLifecycle] == Policy.WriterDataLifecycle(autodispose=False)
    assert qos[Policy.Userdata] == Policy.Userdata(b'typehash=RIHS01_x;')
    assert qos[Policy.DataRepresentation] == Policy.DataRepresentation(
        use_cdrv0_representation=True)


def test_sensor_data_is_best_effort_depth_5_and_latched_writer_keeps_history() -> None:
    qos = to_cyclone(qos_profile_sensor_data)
    assert qos[Policy.Reliability] == Policy.Reliability.BestEffort
    assert qos[Policy.History] == Policy.History.KeepLast(5)
    latched = to_cyclone(QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL),
                         writer=True)
    assert latched[Policy.Durability] == Policy.Durability.TransientLocal
    assert latched[Policy.DurabilityService].history == Policy.History.KeepLast(1)


def test_qos_profile_needs_depth_or_history_and_rejects_unknown_arguments() -> None:
    with pytest.raises(ValueError, match='History and/or depth'):
        QoSProfile(reliability=ReliabilityPolicy.RELIABLE)
    with pytest.raises(TypeError, match='depht'):
        QoSProfile(depht=3)


def test_localhost_range_uses_loopback_unless_the_user_names_interfaces() -> None:
    opts = DiscoveryOptions('LOCALHOST')
    assert '<NetworkInterface address="127.0.0.1"/>' in cyclone_config(opts, {})
    own = '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/>'
    assert '127.0.0.1' not in cyclone_config(opts, {'CYCLONEDDS_URI': own})
    assert '127.0.0.1' not in cyclone_config(DiscoveryOptions('SUBNET'), {})
