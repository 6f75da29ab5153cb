import math

import numpy as np
import pytest

from worm_description.robot import default_robot
from worm_sim.errors import SceneError, SimConfigError
from worm_sim.scene import Box, ground_mu, resolve_surface, Scene, wall
from worm_sim.servo import ServoConfig
from worm_sim.world import PhysicsConfig, World


@pytest.fixture(scope='module')
def world():
    w = World(physics=PhysicsConfig(rate=500, solver_iterations=50))
    w.step(100)
    yield w
    w.close()


def test_robot_rests_flat_on_the_ground_carrying_its_weight(world: World) -> None:
    robot = default_robot()
    contacts = world.contacts()
    assert all(contacts.touching)
    weight = sum(robot.link_masses) * robot.gravity
    assert sum(contacts.normal_force) == pytest.approx(weight, rel=0.02)
    assert world.head_position()[0] == pytest.approx(0.0, abs=1e-4)
    assert world.tail_position()[0] == pytest.approx(-6 * robot.pitch, abs=1e-4)


def test_accessors_return_copies(world: World) -> None:
    q = world.joint_positions()
    q[:] = 99.0
    assert not np.any(world.joint_positions() == 99.0)
    pos, _ = world.base_pose()
    pos[0] = 5.0
    assert world.base_pose()[0][0] != 5.0


def test_link_frames_are_one_pitch_apart(world: World) -> None:
    frames = world.link_frames()
    assert frames.shape == (6, 3)
    assert np.linalg.norm(np.diff(frames, axis=0), axis=1) == pytest.approx(
        [default_robot().pitch] * 5, abs=1e-5)


def test_same_commands_give_identical_trajectories() -> None:
    def run() -> np.ndarray:
        with World(physics=PhysicsConfig(rate=500, solver_iterations=50)) as w:
            rows = []
            for k in range(300):
                w.servo.command_positions([0.3 * math.sin(0.02 * k)] * 5)
                w.step()
                rows.append(np.concatenate([w.joint_positions(), w.base_pose()[0]]))
            return np.array(rows)
    assert np.array_equal(run(), run())


def test_servo_response_time_does_not_depend_on_physics_rate() -> None:
    def t63(rate: float) -> float:
        with World(physics=PhysicsConfig(rate=rate, solver_iterations=50),
                   servo=ServoConfig(time_constant=0.02)) as w:
            w.servo.command_positions([0, 0, 0, 0, 0.1])
            for k in range(int(rate)):
                w.step()
                if w.joint_positions()[4] >= 0.1 * (1 - math.exp(-1)):
                    return (k + 1) / rate
        return math.inf
    assert t63(240) == pytest.approx(0.02, abs=0.006)
    assert t63(1000) == pytest.approx(0.02, abs=0.003)


def test_servo_speed_saturates_at_the_lx16a_rating() -> None:
    robot = default_robot()
    with World(physics=PhysicsConfig(rate=500, solver_iterations=50)) as w:
        w.servo.command_positions([0, 0, 0, 0, 1.2])
        peak = max(abs(w.joint_velocities()[4]) for _ in range(150) if w.step() is None)
    assert peak == pytest.approx(robot.servo.max_speed, rel=0.05)


def test_torque_mode_clamps_to_stall_torque() -> None:
    with World(physics=PhysicsConfig(rate=500, solver_iterations=50)) as w:
        w.servo.command_torques([0, 0, 0, 0, 50.0])
        w.step(20)
        assert w.servo.mode.name == 'TORQUE'
        assert w.joint_positions()[4] > 0.05
        assert w.servo._torques[4] == pytest.approx(default_robot().servo.stall_torque)


def test_surfaces_resolve_presets_and_any_mu() -> None:
    assert ground_mu('smooth_fabric') == 0.15
    assert ground_mu('wood', 'static') == 0.6
    assert resolve_surface(0.8).mu_kinetic == 0.8
    with pytest.raises(SceneError, match='unknown surface'):
        resolve_surface('ice')
    with pytest.raises(SceneError, match='must be a finite number > 0'):
        resolve_surface(-1.0)
    with pytest.raises(SceneError, match="'kinetic' or 'static'"):
        ground_mu('wood', 'rolling')  # type: ignore[arg-type]


def test_scene_builds_from_yaml_and_refuses_bad_boxes() -> None:
    scene = Scene.from_yaml('obstacles:\n  - {size: [0.1, 0.1, 0.1], position: [0.3, 0, 0.05]}\n'
                            'walls:\n  - {x: 1.0}\n')
    assert [b.name for b in scene.obstacles] == ['box_0', 'wall_0']
    assert scene.obstacles[1] == wall('wall_0', 1.0)
    with pytest.raises(SceneError, match='size'):
        Box('b', (0.1, 0, 0.1), (0, 0, 0))
    with pytest.raises(SceneError, match='unknown scene key'):
        Scene.from_dict({'boxes': []})
    with pytest.raises(SceneError, match='unique'):
        Scene((wall('a', 1.0), wall('a', 2.0)))
    with pytest.raises(SceneError, match='obstacle'):
        Scene.from_dict({'obstacles': [{'colour': 'red'}]})


def test_physics_config_refuses_bad_values() -> None:
    with pytest.raises(SimConfigError, match='rate 10'):
        PhysicsConfig(rate=10)
    with pytest.raises(SimConfigError, match='solver_iterations 0'):
        PhysicsConfig(solver_iterations=0)
    with pytest.raises(SimConfigError, match='time_constant'):
        ServoConfig(time_constant=0.0)


def test_quaternion_helpers_match_pybullet(world: World) -> None:
    from worm_sim.world import quat_mul, quat_rotate
    c = world.client
    a = c.getQuaternionFromEuler([0.3, -0.7, 1.1])
    b = c.getQuaternionFromEuler([-0.2, 0.4, 0.9])
    assert quat_mul(a, b) == pytest.approx(c.multiplyTransforms([0, 0, 0], a, [0, 0, 0], b)[1])
    rotated = c.multiplyTransforms([0, 0, 0], a, [0.1, -0.2, 0.3], [0, 0, 0, 1])[0]
    assert quat_rotate(a, (0.1, -0.2, 0.3)) == pytest.approx(rotated)


def test_connecting_prints_nothing_on_stdout() -> None:
    import subprocess
    import sys
    code = ('from worm_sim.client import connect\n'
            'c = connect()\nc.stepSimulation()\nc.disconnect()\nprint("done")\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60, check=True).stdout
    assert out == 'done\n'  # a bare BulletClient prints 'argv[0]=' first
