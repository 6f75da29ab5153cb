import argparse

import pytest

from worm_sim.experiments import kinematic_bound, run_gait
from worm_sim.verbs.sim import register


def test_gait_moves_the_robot_head_forward_by_about_eta_per_cycle() -> None:
    run = run_gait(0.02, 'wood', cycles=1)
    assert run.success
    assert run.head[0] == pytest.approx(0.02, abs=0.002)
    assert run.tail[0] == pytest.approx(0.02, abs=0.002)
    assert run.peak_torque < 0.5 * 1.9


def test_steps_beyond_the_joint_limits_are_not_run_and_say_why() -> None:
    run = run_gait(0.20, 'wood', cycles=1)
    assert not run.success
    assert 'outside its range' in run.reason


def test_kinematic_bound_adds_the_wave_extension_to_eta() -> None:
    assert kinematic_bound(0.02, 0.0762) == pytest.approx(0.02983, abs=2e-5)


def test_sim_verb_regenerates_the_urdf(tmp_path, capsys) -> None:
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    out = tmp_path / 'w.urdf'
    args = parser.parse_args(['sim', 'urdf', '--out', str(out)])
    assert args.func(args) == 0
    assert out.read_text().startswith('<?xml')


def test_anchored_transitions_make_a_large_step_where_the_thesis_gait_slips() -> None:
    from worm_gait.transitions import Transition
    anchored = run_gait(0.10, 'wood', cycles=2, transition=Transition.ANCHORED)
    assert anchored.success, anchored.reason
    assert all(abs(d - 0.10) < 1e-3 for d in anchored.head)   # measured -0.14 mm
    joint = run_gait(0.10, 'wood', cycles=2)
    assert min(joint.head) < 0.05                               # the tail slips back in B->home
