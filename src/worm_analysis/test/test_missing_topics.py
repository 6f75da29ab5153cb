"""Asking a bag for topics it does not have, and `worm bag record` into an existing directory."""

import pytest

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.calibrate_data import load_calibration_data, WindowOptions
from worm_bag.errors import MissingTopicError


def test_compare_with_none_of_the_asked_topics_lists_what_the_bag_has(synthetic_bag):
    options = CompareOptions(topic_a='/hw/joint_states', topic_b='/sim/joint_states',
                             odom='/hw/odom', gait_status='/hw/gait/status',
                             controller_state='/hw/controller/state')
    with pytest.raises(MissingTopicError, match=r'/hw/joint_states is not in bag .*it has: '
                                                r'.*/worm/joint_states \[sensor_msgs'):
        build_report(str(synthetic_bag()), options=options)


def test_calibrate_with_none_of_the_asked_topics_lists_what_the_bag_has(synthetic_bag):
    window = WindowOptions(commands='/hw/joint_commands', states='/hw/joint_states', odom='')
    with pytest.raises(MissingTopicError, match=r'/hw/joint_commands is not in bag .*it has: '
                                                r'.*/worm/odom \[nav_msgs'):
        load_calibration_data(str(synthetic_bag()), window)
