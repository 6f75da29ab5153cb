import argparse
import json

import pytest

from worm_description.robot import default_robot
from worm_gait.cycle import plan_cycle
from worm_gait.errors import GaitParameterError
from worm_gait.plotting import head_positions, plot_cycle
from worm_gait.verbs.gait import register


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog='worm')
    register(parser.add_subparsers(dest='verb'))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_gait_ik_prints_theta_in_degrees_and_radians(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['gait', 'ik', '--step', '0.02']) == 0
    out = capsys.readouterr().out
    assert 'θ = 29.6844° (0.518090 rad)' in out


def test_gait_ik_json_has_theta_and_bounds(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['gait', 'ik', '--step', '0.02', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['success'] and doc['hump_angle_deg'] == pytest.approx(29.6844, abs=1e-4)
    assert doc['displacement_upper_bound'] > 0.02


def test_gait_ik_refusal_exits_1_with_the_reason(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['gait', 'ik', '--step', '-0.01', '--json']) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)['hump_angle_rad'] is None
    assert 'η = -0.01 m must be > 0' in captured.err


def test_gait_table_json_has_every_row(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['gait', 'table', '--json']) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 11
    assert all(abs(r['difference_deg']) <= 0.02 for r in rows)


def test_gait_table_text_marks_the_unreachable_row(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['gait', 'table']) == 0
    assert 'no: step length η = 0.2 m' in capsys.readouterr().out


def test_gait_plot_writes_a_png(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'cycle.png'
    assert run(['gait', 'plot', '--step', '0.02', '--out', str(out), '--rate', '50']) == 0
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert out.stat().st_size > 10_000


def test_gait_plot_refuses_a_too_fast_cycle(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'x.png'
    assert run(['gait', 'plot', '--step', '0.02', '--phase-time', '0.1', '--out', str(out)]) == 1
    assert 'rad/s' in capsys.readouterr().err and not out.exists()


def test_plot_cycle_raises_on_a_refused_plan(tmp_path) -> None:
    plan = plan_cycle(-1.0, 1.0, default_robot())
    with pytest.raises(GaitParameterError, match='cannot plot a refused plan'):
        plot_cycle(plan, tmp_path / 'x.png')


def test_head_positions_follow_the_anchoring() -> None:
    robot = default_robot()
    assert head_positions(plan_cycle(0.02, 1.0, robot)) == [0.0, 0.0, 0.0, 0.02]
    assert head_positions(plan_cycle(0.02, 1.0, robot, -1)) == [0.0, -0.02, -0.02, -0.02]
