import argparse
import json
import math

import numpy as np
import pytest

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.compare import estimate_lag
from worm_analysis.errors import JointMismatchError, NotEnoughDataError
from worm_analysis.report import to_dict, to_markdown
from worm_bag.errors import BagReadError, MessageTypeError, MissingTopicError
from worm_bag.verbs import bag as bag_verb


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_compare_recovers_planted_lag_offset_and_error(synthetic_bag, planted, storage):
    run = planted()
    report = build_report(str(synthetic_bag(run, storage)))
    j = report.joints
    assert j.names == ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')
    assert j.time_source == 'header'
    assert j.lag.success and abs(j.lag.lag - run.lag) < 0.003  # 0.3 of a 10 ms sample
    np.testing.assert_allclose(j.offset, run.offset, atol=1.5e-3)
    expected_rms = np.sqrt(np.square(run.offset) + run.noise ** 2)
    np.testing.assert_allclose(j.rms_lag_corrected, expected_rms, atol=1.5e-3)
    assert np.all(j.rms > j.rms_lag_corrected)  # the lag itself is error before removal


def test_compare_recovers_displacement_per_cycle_against_eta(synthetic_bag, planted):
    run = planted()
    d = build_report(str(synthetic_bag(run))).displacement['hardware']
    assert d.per_cycle.size == math.floor(run.duration / run.cycle_time) - 1 + 0  # complete ones
    np.testing.assert_allclose(d.per_cycle, run.actual, atol=2e-4)
    np.testing.assert_allclose(d.error, run.actual - run.eta, atol=2e-4)


def test_compare_gives_tracking_metrics_per_control_law(synthetic_bag, planted):
    run = planted()
    ctrls = build_report(str(synthetic_bag(run))).controllers['hardware']
    assert [c.law for c in ctrls] == ['pd', 'pid']
    for c in ctrls:
        np.testing.assert_allclose(c.rms, np.abs(run.controller_error), atol=1e-12)
        np.testing.assert_allclose(c.max_abs, np.abs(run.controller_error), atol=1e-12)
        span = c.t[-1] - c.t[0]
        np.testing.assert_allclose(c.iae, np.abs(run.controller_error) * span, rtol=1e-9)


def test_two_runs_of_the_same_topic_are_aligned_from_their_starts(synthetic_bag, planted):
    first = synthetic_bag(planted(), name='one')
    second = synthetic_bag(planted(start=1_800_000_000.0), name='two')
    report = build_report(str(first), str(second))
    assert [s.topic for s in report.streams] == ['/worm/joint_states'] * 2
    assert [s.label for s in report.streams] == ['one', 'two']
    assert abs(report.joints.lag.lag) < 0.003
    assert report.joints.rms_total < 0.01  # same trajectory, different noise and jitter
    assert set(report.displacement) == {'one', 'two'}


def test_lag_sign_is_positive_when_a_is_later():
    t = np.arange(0, 10, 0.01)
    b = np.sin(2 * np.pi * 0.4 * t)[:, None]
    a = np.sin(2 * np.pi * 0.4 * (t - 0.25))[:, None]
    est = estimate_lag(t, a, t, b, 0.01, 1.0)
    assert est.success and abs(est.lag - 0.25) < 1e-3 and est.correlation > 0.99


def test_lag_at_the_search_edge_is_flagged_unreliable():
    t = np.arange(0, 10, 0.01)
    b = np.sin(2 * np.pi * 0.1 * t)[:, None]
    a = np.sin(2 * np.pi * 0.1 * (t - 0.9))[:, None]
    est = estimate_lag(t, a, t, b, 0.01, 0.3)
    assert not est.success and 'edge' in est.reason


def test_missing_topic_lists_what_the_bag_has(synthetic_bag):
    path = synthetic_bag(drop={'/worm/twin/joint_states'})
    with pytest.raises(MissingTopicError, match=r'/worm/twin/joint_states is not in bag .*'
                                                r'it has: .*/worm/joint_states \[sensor_msgs'):
        build_report(str(path))


def test_topic_of_another_type_is_refused(synthetic_bag):
    path = synthetic_bag()
    with pytest.raises(MessageTypeError, match='is nav_msgs/msg/Odometry, need sensor_msgs'):
        build_report(str(path), options=CompareOptions(topic_b='/worm/odom'))


def test_mismatched_joint_names_are_named(synthetic_bag, planted):
    names = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'tail')
    path = synthetic_bag(planted(b_names=names))
    with pytest.raises(JointMismatchError, match=r"only in /worm/joint_states: \['joint_5'\]; "
                                                 r"only in /worm/twin/joint_states: \['tail'\]"):
        build_report(str(path))


def test_streams_without_time_overlap_are_refused(synthetic_bag, tmp_path):
    from worm_analysis.compare import compare_joints
    from worm_bag.reader import JointSeries

    names = ('j',)
    a = JointSeries('/a', np.arange(0, 1, 0.1), names, np.zeros((10, 1)), 'header')
    b = JointSeries('/b', np.arange(5, 6, 0.1), names, np.zeros((10, 1)), 'header')
    with pytest.raises(NotEnoughDataError, match='do not overlap in time'):
        compare_joints(a, b)


def test_a_missing_bag_is_reported_by_path(tmp_path):
    with pytest.raises(BagReadError, match=r'bag .*nowhere does not exist'):
        build_report(str(tmp_path / 'nowhere'))
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagReadError, match=r'cannot read bag .*empty'):
        build_report(str(tmp_path / 'empty'))


def test_missing_optional_topics_become_notes(synthetic_bag):
    path = synthetic_bag(drop={'/worm/odom', '/worm/controller/state'})
    report = build_report(str(path))
    assert report.displacement == {} and report.controllers == {}
    assert any('no /worm/odom' in n for n in report.notes)
    assert 'no tracking metrics' in to_markdown(report)


def test_json_report_is_valid_and_in_si_units(synthetic_bag, planted):
    data = to_dict(build_report(str(synthetic_bag(planted()))))
    text = json.dumps(data)
    back = json.loads(text)
    assert back['joints']['per_joint']['joint_3']['offset_rad'] == pytest.approx(0.03, abs=2e-3)
    assert back['displacement']['hardware']['per_cycle_m'][0] == pytest.approx(0.016, abs=2e-4)
    assert back['controllers']['hardware'][0]['law'] == 'pd'


def _cli(argv):
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    bag_verb.register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_compare_prints_markdown_and_writes_plots(synthetic_bag, tmp_path, capsys):
    path = synthetic_bag()
    assert _cli(['bag', 'compare', str(path), '--plots', str(tmp_path / 'plots')]) == 0
    out = capsys.readouterr().out
    assert out.startswith('# worm bag compare') and '| joint_3 |' in out
    names = sorted(p.name for p in (tmp_path / 'plots').iterdir())
    assert names == ['controller_pd.png', 'controller_pd_error.png', 'controller_pid.png',
                     'controller_pid_error.png', 'displacement.png', 'joint_errors.png',
                     'joints.png']


def test_cli_compare_json_parses(synthetic_bag, capsys):
    path = str(synthetic_bag())
    assert _cli(['bag', 'compare', path, '--json']) == 0
    streams = json.loads(capsys.readouterr().out)['streams']
    assert streams == {
        'reference': {'label': 'hardware', 'topic': '/worm/joint_states', 'bag': path},
        'compared': {'label': 'twin', 'topic': '/worm/twin/joint_states', 'bag': path}}


def test_cli_record_without_a_runtime_says_so(capsys, monkeypatch):
    monkeypatch.setattr(bag_verb, 'find_source_factory', lambda: None)
    assert _cli(['bag', 'record', '/worm/joint_states']) == 2
    assert 'needs the ROS runtime' in capsys.readouterr().err
