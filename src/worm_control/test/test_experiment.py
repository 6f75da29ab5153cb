import json

import numpy as np
import pytest

from worm_cli.cli import main
from worm_control.dynamics import ChainParameters, JointModel
from worm_control.errors import ConfigError
from worm_control.experiment import CompareConfig, run_compare
from worm_control.laws import PD
from worm_control.metrics import joint_metrics
from worm_control.simulate import simulate_torque, Trajectory


SHORT = CompareConfig(duration=0.3, dt=2e-3, servo_duration=0.4, memory_s=0.2)


def test_comparison_is_deterministic():
    a, b = run_compare(SHORT), run_compare(SHORT)
    for ra, rb in zip(a.torque_runs + a.servo_runs, b.torque_runs + b.servo_runs, strict=True):
        np.testing.assert_array_equal(ra.q, rb.q)
        np.testing.assert_array_equal(ra.u, rb.u)
    assert a.as_dict() == b.as_dict()


def test_comparison_runs_every_law_in_both_modes():
    result = run_compare(SHORT)
    assert [m.law for m in result.torque_metrics] == ['pd', 'pid', 'fpid', 'smc']
    assert [m.law for m in result.servo_metrics] == ['pd', 'pid', 'fpid', 'smc']
    assert not any(m.diverged for m in result.torque_metrics + result.servo_metrics)


def test_servo_mode_respects_the_rated_speed():
    result = run_compare(SHORT)
    speed = SHORT.robot.servo.max_speed
    for run in result.servo_runs:
        assert np.max(np.abs(run.qd)) <= speed * (1 + 1e-9)


def test_zoh_pd_with_thesis_gains_diverges_at_1_khz():
    model = JointModel(ChainParameters.from_robot(SHORT.robot), 0.5, False)
    run = simulate_torque(PD(5, 12.0, 4.0), model, np.radians([0, 45, -45, -45, 45]), 0.05,
                          1e-3, hold='zoh')
    assert run.diverged


def test_metrics_of_a_first_order_step():
    t = np.linspace(0, 5, 5001)
    q = 1 - np.exp(-t)
    m = joint_metrics(t, q, 1.0, 0.0, 0.02)
    assert m.rise_time == pytest.approx(np.log(9), abs=2e-3)       # 10 %→90 % of e^{−t}
    assert m.settling_time == pytest.approx(np.log(50), abs=2e-3)
    assert m.overshoot == 0.0
    assert m.iae == pytest.approx(1 - np.exp(-5), rel=1e-4)


def test_unsettled_run_reports_not_reached():
    t = np.linspace(0, 1, 101)
    m = joint_metrics(t, 0.5 * t, 1.0, 0.0, 0.02)
    assert m.settling_time is None and m.rise_time is None


def test_compare_config_refuses_bad_values():
    with pytest.raises(ConfigError, match='dt -1'):
        CompareConfig(dt=-1)
    with pytest.raises(ConfigError, match='unknown law'):
        CompareConfig(laws=('pd', 'lqr'))


def test_compare_verb_prints_json(capsys, tmp_path):
    code = main(['control', 'compare', '--json', '--duration', '0.1', '--dt', '0.002',
                 '--servo-duration', '0.2', '--laws', 'pd,smc', '--plots', str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert [r['law'] for r in data['torque']] == ['pd', 'smc']
    assert data['torque'][0]['gains'] == {'kp': 12.0, 'kd': 4.0}
    assert (tmp_path / 'control_torque_angles.png').stat().st_size > 10_000
    assert (tmp_path / 'control_servo_velocities.png').is_file()


def test_trajectory_type_is_what_runs_return():
    assert isinstance(run_compare(CompareConfig(duration=0.02, servo_duration=0.04,
                                                laws=('pd',))).torque_runs[0], Trajectory)
