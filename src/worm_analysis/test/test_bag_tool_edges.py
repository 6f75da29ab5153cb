"""``worm bag compare | calibrate``: bad arguments, unwritable outputs and malformed samples."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from worm_analysis.analysis import build_report, CompareOptions
from worm_analysis.errors import CompareOptionError
from worm_analysis.report import to_dict, to_markdown
from worm_dds.typestore import typestore


def _worm(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'worm_cli', *args], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize(('args', 'says'), [
    (['--max-lag', '-1'], 'argument --max-lag: -1 must be > 0'),
    (['--max-lag', 'nan'], 'argument --max-lag: nan is not finite'),
    (['--a', 'joint_states'], "topic_a 'joint_states': expected an absolute topic name"),
    (['--odom-twin', 'twin/odom'], "odom_twin 'twin/odom': expected an absolute topic name"),
    (['--odom-twin', '/worm/odom'], "odom and odom_twin are both '/worm/odom'"),
])
def test_a_bad_compare_argument_is_a_one_line_usage_error(synthetic_bag, args: list[str],
                                                          says: str) -> None:
    done = _worm('bag', 'compare', str(synthetic_bag()), *args)
    assert done.returncode == 2
    assert says in done.stderr and 'Traceback' not in done.stderr
    assert done.stdout == ''   # nothing computed


def test_plots_into_a_folder_that_cannot_be_made_is_refused_before_the_work(
        synthetic_bag, tmp_path: Path) -> None:
    blocker = tmp_path / 'file'
    blocker.write_text('')
    done = _worm('bag', 'compare', str(synthetic_bag()), '--plots', str(blocker / 'plots'))
    assert done.returncode == 2, done.stderr
    assert done.stdout == '' and 'Traceback' not in done.stderr
    assert f'--plots: cannot create {blocker / "plots"}' in done.stderr


@pytest.mark.parametrize(('args', 'says'), [
    (['--surface', 'woood'], "unknown surface 'woood'; presets:"),
    (['--duration', '0'], 'argument --duration: 0 must be > 0'),
    (['--iterations', '2.5'], "argument --iterations: '2.5' is not a number"),
])
def test_a_bad_calibrate_argument_is_a_one_line_usage_error(synthetic_bag, args: list[str],
                                                            says: str) -> None:
    done = _worm('bag', 'calibrate', str(synthetic_bag()), *args)
    assert done.returncode == 2
    assert says in done.stderr and 'Traceback' not in done.stderr


def test_calibrate_output_into_a_folder_that_cannot_be_made_is_refused_first(
        synthetic_bag, tmp_path: Path) -> None:
    (tmp_path / 'file').write_text('')
    out = tmp_path / 'file' / 'params.yaml'
    done = _worm('bag', 'calibrate', str(synthetic_bag()), '--out', str(out))
    assert done.returncode == 2
    assert f'--out {out}: cannot create {out.parent}' in done.stderr
    assert done.stdout == ''


def test_compare_options_refuse_a_lag_range_that_is_not_positive() -> None:
    with pytest.raises(CompareOptionError, match=r'max_lag -1.0: expected a positive number'):
        CompareOptions(max_lag=-1.0)


def _malformed_run(kit, tmp_path: Path) -> tuple[Path, Path]:
    """The same run twice: clean, and with malformed hardware samples added."""
    store = typestore()
    clean = kit.messages(kit.Run(duration=6.0), np.random.default_rng(3))
    kind = store.types['sensor_msgs/msg/JointState']
    bad = []
    for k, (topic, msgtype, t, msg) in enumerate(clean):
        if topic != '/worm/joint_states' or k % 10:
            continue
        short = kind(msg.header, list(msg.name[:2]), np.asarray(msg.position[:1]),
                     np.zeros(1), np.zeros(1))
        nan = kind(msg.header, list(msg.name), np.full(5, np.nan), np.zeros(5), np.zeros(5))
        bad += [(topic, msgtype, t + 1e-4, short), (topic, msgtype, t + 2e-4, nan)]
    return (kit.write_bag(tmp_path / 'clean', clean),
            kit.write_bag(tmp_path / 'bad', clean + bad))


def test_malformed_samples_are_skipped_counted_and_reported_never_a_number(
        bag_kit, tmp_path: Path) -> None:
    clean, bad = _malformed_run(bag_kit, tmp_path)
    good = build_report(str(clean))
    report = build_report(str(bad))
    assert good.joints is not None and report.joints is not None
    assert report.joints.rms_total == pytest.approx(good.joints.rms_total, rel=0.05)
    assert np.all(np.isfinite(report.joints.rms)) and report.joints.rms_total > 0
    counts = report.skipped[f'{bad}:/worm/joint_states']
    n = counts['names and values differ in length']
    assert n > 0 and counts['a value not finite'] == n
    assert counts['total'] == np.arange(0.0, 6.0, 0.01).size + 2 * n   # every sample read
    assert f'{2 * n} of {counts["total"]} samples skipped' in to_markdown(report)
    assert to_dict(report)['skipped_samples'] == report.skipped


def test_malformed_samples_leave_no_library_warning_on_stderr(bag_kit, tmp_path: Path) -> None:
    _, bad = _malformed_run(bag_kit, tmp_path)
    done = _worm('bag', 'compare', str(bad))
    assert done.returncode == 0, done.stderr
    assert done.stderr == ''
    assert 'n/a' not in done.stdout


def test_a_bad_metadata_file_is_one_line_naming_the_file(synthetic_bag) -> None:
    bag = synthetic_bag()
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [\n')
    done = _worm('bag', 'compare', str(bag))
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f'{bag}/metadata.yaml' in lines[0] and 'line 2' in lines[0]


def test_a_type_without_a_definition_names_the_type_and_its_topics(synthetic_bag) -> None:
    import sqlite3
    bag = synthetic_bag()
    db = next(bag.glob('*.db3'))
    with sqlite3.connect(db) as con:
        con.execute("update topics set type='foo_msgs/msg/Bar' where name='/worm/odom'")
    for meta in [bag / 'metadata.yaml']:
        meta.write_text(meta.read_text().replace('nav_msgs/msg/Odometry', 'foo_msgs/msg/Bar'))
    done = _worm('bag', 'compare', str(bag))
    assert done.returncode == 1
    assert "message type 'foo_msgs/msg/Bar' (topic /worm/odom) has no definition" in done.stderr


def test_a_bag_whose_nodes_saw_a_second_system_is_not_valid(bag_kit, tmp_path: Path) -> None:
    store = typestore()
    t = store.types
    msgs = bag_kit.messages(bag_kit.Run(duration=4.0), np.random.default_rng(5))
    header = msgs[0][3].header
    status = t['diagnostic_msgs/msg/DiagnosticStatus'](
        1, 'controller: sole publisher',
        'another publisher of /worm/joint_commands (2 publishers): a second system?',
        'controller', [])
    array = t['diagnostic_msgs/msg/DiagnosticArray'](header, [status])
    bag = bag_kit.write_bag(tmp_path / 'shared', msgs + [
        ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', 2.0, array)])
    report = build_report(str(bag))
    assert report.problem.startswith('two systems shared the domain: controller: another '
                                     'publisher of /worm/joint_commands')
    assert to_dict(report)['valid'] is False
    assert '**NOT VALID: two systems shared the domain' in to_markdown(report)
