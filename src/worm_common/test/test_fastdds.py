"""When our Fast DDS discovery profile applies, and that it says what its module says."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from worm_common.fastdds import describe, discovery_profile, PROFILE, use_discovery_profile


#: The XML namespace of Fast DDS profiles.
NS = {'d': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def test_the_profile_applies_to_fast_dds_only_and_never_over_the_users() -> None:
    assert discovery_profile({}) == PROFILE
    assert discovery_profile({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'}) == PROFILE
    assert discovery_profile({'RMW_IMPLEMENTATION': 'rmw_fastrtps_dynamic_cpp'}) == PROFILE
    assert discovery_profile({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}) is None
    assert discovery_profile({'FASTRTPS_DEFAULT_PROFILES_FILE': '/mine.xml'}) is None
    assert discovery_profile({'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'}) is None
    assert discovery_profile({'WORM_FASTDDS_PROFILE': '0'}) is None


def test_use_names_the_file_in_the_environment_once() -> None:
    env: dict[str, str] = {}
    assert use_discovery_profile(env) == PROFILE
    assert env == {'FASTRTPS_DEFAULT_PROFILES_FILE': str(PROFILE)}
    assert use_discovery_profile(env) is None      # named now: left as it is
    mine = {'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'}
    use_discovery_profile(mine)
    assert mine == {'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'}


def _seconds(node: ET.Element | None) -> float:
    assert node is not None
    sec, nanosec = node.findtext('d:sec', '0', NS), node.findtext('d:nanosec', '0', NS)
    return float(sec) + float(nanosec) / 1e9


def test_the_shipped_profile_is_the_default_one_with_the_announcements_documented() -> None:
    participant = ET.parse(PROFILE).getroot().find('d:profiles/d:participant', NS)
    assert participant is not None and participant.get('is_default_profile') == 'true'
    config = participant.find('d:rtps/d:builtin/d:discovery_config', NS)
    assert config is not None
    burst = config.find('d:initialAnnouncements', NS)
    assert burst is not None
    count = int(burst.findtext('d:count', '0', NS))
    assert (count, _seconds(burst.find('d:period', NS))) == (50, 0.1)    # 5 s, every 0.1 s
    assert _seconds(config.find('d:leaseAnnouncement', NS)) == 1.0
    # Only the announcements differ from Fast DDS's defaults.
    assert [child.tag.split('}')[1] for child in config] == ['initialAnnouncements',
                                                             'leaseAnnouncement']


def test_describe_says_whose_profile_a_process_gets() -> None:
    assert describe({}) == f"{PROFILE} (worm_common's discovery profile)"
    assert describe({'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'}) == \
        '/mine.xml (yours, from FASTDDS_DEFAULT_PROFILES_FILE)'
    ours = {'FASTRTPS_DEFAULT_PROFILES_FILE': str(PROFILE)}
    assert describe(ours).endswith("(worm_common's discovery profile, "
                                   "from FASTRTPS_DEFAULT_PROFILES_FILE)")
    assert describe({'WORM_FASTDDS_PROFILE': '0'}) == \
        "Fast DDS's defaults (WORM_FASTDDS_PROFILE=0)"
    assert describe({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}) == \
        'none of ours (rmw_cyclonedds_cpp is not Fast DDS)'
