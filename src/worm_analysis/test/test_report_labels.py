"""The report in the user's words: hardware and twin, topics or runs; the lag's sign in words."""

from __future__ import annotations

import json
from pathlib import Path
import re
from typing import Any

import numpy as np
import pytest

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.errors import CompareOptionError
from worm_analysis.labels import run_names
from worm_analysis.report import to_dict, to_markdown
from worm_dds.typestore import typestore


#: A lone ``a`` or ``b`` (not part of a word, path or topic): the labels the report used to show.
BARE = re.compile(r'(?<![\w/.\-])[ab](?![\w/.\-])')


def _strings(value: Any) -> list[str]:
    """Every key and string value in a JSON-like value."""
    if isinstance(value, dict):
        return [s for k, v in value.items() for s in [k, *_strings(v)]]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    return [value] if isinstance(value, str) else []


def _renamed(msgs: list[Any], old: str, new: str) -> list[Any]:
    return [(new if m[0] == old else m[0], *m[1:]) for m in msgs]


def _with_twin_odom(kit: Any, run: Any, twin_actual: float) -> list[Any]:
    """A run with the robot's odometry and the twin's (``twin_actual`` per cycle)."""
    msgs = kit.messages(run, np.random.default_rng(5))
    twin = kit.messages(kit.Run(duration=run.duration, actual=twin_actual),
                        np.random.default_rng(6))
    return msgs + [('/worm/twin/odom', *m[1:]) for m in twin if m[0] == '/worm/odom']


def _diagnostics(kit: Any, duration: float) -> list[Any]:
    ts = typestore().types
    out = []
    for k, t in enumerate(np.arange(0.5, duration, 1.0)):
        sec = int(t)
        header = ts['std_msgs/msg/Header'](
            ts['builtin_interfaces/msg/Time'](1_700_000_000 + sec, int((t - sec) * 1e9)), '')
        values = [ts['diagnostic_msgs/msg/KeyValue'](key, value) for key, value in (
            ('real_time_factor', '0.999' if k else '1.0'), ('dropped_s', '0.0'),
            ('real_time', 'true'), ('tick_mean_ms', '0.4'), ('cpu_percent', '30'))]
        status = ts['diagnostic_msgs/msg/DiagnosticStatus'](0, 'twin: simulation', 'ok', 'twin',
                                                            values)
        out.append(('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', float(t),
                    ts['diagnostic_msgs/msg/DiagnosticArray'](header, [status])))
    return out


def test_a_default_bag_is_hardware_against_twin_in_markdown_and_json(bag_kit,
                                                                   tmp_path: Path) -> None:
    run = bag_kit.Run()
    msgs = _with_twin_odom(bag_kit, run, 0.018) + _diagnostics(bag_kit, run.duration)
    bag = bag_kit.write_bag(tmp_path / 'bag', msgs)
    report = build_report(str(bag))
    text = to_markdown(report)
    assert '## Joints: twin − hardware' in text
    assert 'hardware (`/worm/joint_states`) against twin (`/worm/twin/joint_states`)' in text
    assert '## Displacement: hardware (`/worm/odom`)' in text
    assert '## Displacement: twin (`/worm/twin/odom`)' in text
    assert '## Controller `pd`: hardware' in text
    assert 'Twin: real-time factor 0.999 at worst' in text
    assert '(a)' not in text and not BARE.findall(text), BARE.findall(text)
    data = to_dict(report)
    assert data['streams'] == {
        'reference': {'label': 'hardware', 'topic': '/worm/joint_states', 'bag': str(bag)},
        'compared': {'label': 'twin', 'topic': '/worm/twin/joint_states', 'bag': str(bag)}}
    assert data['labels_from'] == 'role'
    assert data['error_convention'] == 'twin - hardware'
    assert data['lag_convention'].startswith('lag_s > 0: the hardware lags the twin')
    assert set(data['displacement']) == {'hardware', 'twin'}
    assert data['displacement']['twin']['odometry'] == 'twin'
    assert data['displacement']['twin']['topic'] == '/worm/twin/odom'
    assert set(data['controllers']) == {'hardware'} and set(data['twin_by_run']) == {'twin'}
    strings = _strings(json.loads(json.dumps(data)))
    assert not [s for s in strings if BARE.search(s)]


def test_a_twin_mode_bag_gets_the_twins_displacement(bag_kit, tmp_path: Path) -> None:
    run = bag_kit.Run()
    msgs = _renamed(bag_kit.messages(run, np.random.default_rng(2)), '/worm/odom',
                    '/worm/twin/odom')
    report = build_report(str(bag_kit.write_bag(tmp_path / 'twin_mode', msgs)))
    assert set(report.displacement) == {'twin'}
    np.testing.assert_allclose(report.displacement['twin'].per_cycle, run.actual, atol=2e-4)
    text = to_markdown(report)
    assert '## Displacement: twin (`/worm/twin/odom`)' in text
    assert 'no displacement' not in text
    assert 'no /worm/odom [nav_msgs/msg/Odometry]: no hardware displacement' in text


def test_both_odometries_are_reported_each_by_whose_it_is(bag_kit, tmp_path: Path) -> None:
    run = bag_kit.Run()
    bag = bag_kit.write_bag(tmp_path / 'both', _with_twin_odom(bag_kit, run, 0.018))
    report = build_report(str(bag))
    np.testing.assert_allclose(report.displacement['hardware'].per_cycle, 0.016, atol=2e-4)
    np.testing.assert_allclose(report.displacement['twin'].per_cycle, 0.018, atol=2e-4)


def test_the_twins_odometry_topic_is_an_option(bag_kit, tmp_path: Path) -> None:
    msgs = _renamed(bag_kit.messages(bag_kit.Run(), np.random.default_rng(2)), '/worm/odom',
                    '/sim/odom')
    bag = bag_kit.write_bag(tmp_path / 'sim_odom', msgs)
    assert build_report(str(bag)).displacement == {}
    report = build_report(str(bag), options=CompareOptions(odom_twin='/sim/odom'))
    assert set(report.displacement) == {'twin'}
    assert report.displacement['twin'].topic == '/sim/odom'


@pytest.mark.parametrize(('options', 'says'), [
    ({'odom_twin': 'worm/twin/odom'}, "odom_twin 'worm/twin/odom': expected an absolute topic"),
    ({'odom_twin': '/worm/odom'}, "odom and odom_twin are both '/worm/odom'"),
    ({'odom': '/worm/twin/odom'}, "odom and odom_twin are both '/worm/twin/odom'"),
])
def test_the_odometry_topics_are_checked(options: dict[str, str], says: str) -> None:
    with pytest.raises(CompareOptionError, match=re.escape(says)):
        CompareOptions(**options)


def _lag_ms(sentence: str, verb: str) -> float:
    found = re.search(rf'the hardware {verb} the twin by (\d+\.\d) ms', sentence)
    assert found, sentence
    return float(found.group(1))


@pytest.mark.parametrize(('lag', 'verb'), [(0.12, 'lags'), (-0.08, 'leads')])
def test_the_lags_sign_is_said_in_words(synthetic_bag, planted, lag: float, verb: str) -> None:
    report = build_report(str(synthetic_bag(planted(lag=lag))))
    text = to_markdown(report)
    assert abs(_lag_ms(text, verb) - abs(lag) * 1e3) < 3
    line = next(ln for ln in text.splitlines() if ln.startswith('Lag: '))
    assert line.startswith(f'Lag: the hardware {verb} the twin by ')
    joints = to_dict(report)['joints']
    assert joints['lag_text'].startswith(f'the hardware {verb} the twin by ')
    assert abs(_lag_ms(joints['lag_text'], verb) - abs(lag) * 1e3) < 3
    assert np.sign(joints['lag_s']) == np.sign(lag)


def test_topics_given_are_named_by_their_topic(synthetic_bag) -> None:
    options = CompareOptions(topic_a='/worm/twin/joint_states', topic_b='/worm/joint_states')
    report = build_report(str(synthetic_bag()), options=options)
    text = to_markdown(report)
    assert '## Joints: `/worm/joint_states` − `/worm/twin/joint_states`' in text
    # The planted hardware lags the twin; with the twin as the reference it leads.
    assert re.search(r'Lag: /worm/twin/joint_states leads /worm/joint_states by 1[12]\d\.\d ms',
                     text), text
    data = to_dict(report)
    assert [s['label'] for s in data['streams'].values()] == ['/worm/twin/joint_states',
                                                             '/worm/joint_states']
    assert data['labels_from'] == 'topic'
    assert data['error_convention'] == '/worm/joint_states - /worm/twin/joint_states'
    assert not BARE.findall(text)


def test_two_runs_are_named_by_their_bags(synthetic_bag, planted, tmp_path: Path) -> None:
    first = synthetic_bag(planted(), name='monday')
    second = synthetic_bag(planted(lag=0.0, start=1_800_000_000.0), name='tuesday')
    report = build_report(str(first), str(second))
    text = to_markdown(report)
    assert '## Joints: run tuesday − run monday' in text
    assert re.search(r'Lag: run monday lags run tuesday by 1[12]\d\.\d ms', text), text
    assert '## Controller `pd`: run monday' in text and '## Displacement: run tuesday' in text
    assert not BARE.findall(text)
    data = to_dict(report)
    assert data['streams']['reference']['label'] == 'monday'
    assert data['streams']['compared'] == {'label': 'tuesday', 'topic': '/worm/joint_states',
                                           'bag': str(second)}
    assert set(data['displacement']) == set(data['controllers']) == {'monday', 'tuesday'}
    from worm_analysis.plots import write_plots
    names = {p.name for p in write_plots(report, tmp_path / 'plots')}
    assert {'controller_pd_monday.png', 'controller_pid_tuesday_error.png'} <= names


def test_bags_of_the_same_name_are_told_apart() -> None:
    assert run_names(('/data/mon/bag', '/data/tue/bag')) == ('mon/bag', 'tue/bag')
    assert run_names(('/data/x', '/data/y/')) == ('x', 'y')
    assert run_names(('/data/bag', '/data/bag')) == ('bag (1)', 'bag (2)')


def test_every_plot_has_a_title_and_legends_name_the_streams(
        bag_kit, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    from worm_analysis.plots import write_plots

    seen: dict[str, tuple[str, list[str]]] = {}
    save = Figure.savefig

    def record(fig: Figure, path: Any, *args: Any, **kwargs: Any) -> None:
        legends = [t.get_text() for ax in fig.axes if (lg := ax.get_legend())
                   for t in lg.get_texts()]
        seen[Path(path).name] = (fig.get_suptitle(), legends)
        save(fig, path, *args, **kwargs)

    monkeypatch.setattr(Figure, 'savefig', record)
    run = bag_kit.Run(duration=7.0)
    bag = bag_kit.write_bag(tmp_path / 'bag', _with_twin_odom(bag_kit, run, 0.018))
    written = write_plots(build_report(str(bag)), tmp_path / 'plots')
    assert sorted(seen) == sorted(p.name for p in written)
    assert all(title for title, _ in seen.values()), seen
    for name, (title, legends) in seen.items():
        assert not BARE.findall(title) and not [t for t in legends if BARE.search(t)], name
    assert seen['joints.png'] == ('Joint angles: hardware and twin',
                                  ['hardware (/worm/joint_states)',
                                   'twin (/worm/twin/joint_states)'])
    assert seen['joint_errors.png'][0].startswith('Joint error twin − hardware\n'
                                                  '(the hardware lags the twin by ')
    title, legends = seen['displacement.png']
    assert title == 'Head displacement: hardware, twin'
    assert {'hardware (/worm/odom)', 'twin (/worm/twin/odom)', 'actual (hardware)',
            'actual (twin)'} <= set(legends)
    assert seen['controller_pd.png'][0] == 'PD controller: trajectory (hardware)'
