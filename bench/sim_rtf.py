"""
Speed of the twin core against a bare PyBullet loop of the same model and settings, and pacing.

Run: ``.venv/bin/python bench/sim_rtf.py [--steps N] [--pace-seconds S]``. Prints JSON with
1. steps/s of a bare loop (5 position motors set, stepSimulation, getJointStates per step) and
   of the core (command + advance(dt) per physics step, outputs built every step, 16-ray sensor at
   20 Hz), interleaved in one run, and their ratio (goal ≥ 0.8);
2. the real-time factor of the core advancing 20 ms per call (a 50 Hz node), sensor on;
3. the lateness of a sleeping real-time pacer at 100 Hz with the core stepping (goal p99 < 2 ms;
   bench/pacer.py, not the twin node's timer-driven loop);
4. the CPU a simulated second costs with the robot lying flat at rest (21 ground contacts, the
   dearest case: about 4x a humped step) and moving, for the experiments' solver setting and the
   twin node's real-time one (1.0 = a whole core to keep real time).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time

import numpy as np
from pacer import Pacer
import pybullet
from pybullet_utils.bullet_client import BulletClient

from worm_description.robot import default_robot
from worm_sim.config import TwinConfig
from worm_sim.twin import TwinCore
from worm_sim.urdf import robot_urdf
from worm_sim.world import PhysicsConfig, REAL_TIME_PHYSICS, World


def _targets(k: int) -> list[float]:
    return [0.4 * math.sin(2 * math.pi * 0.3 * k / PhysicsConfig.rate + j) for j in range(5)]


def bare_loop(steps: int) -> float:
    robot, ph = default_robot(), PhysicsConfig()
    c = BulletClient(pybullet.DIRECT)
    with tempfile.NamedTemporaryFile('w', suffix='.urdf') as f:
        f.write(robot_urdf(robot))
        f.flush()
        c.setGravity(0, 0, -robot.gravity)
        c.setPhysicsEngineParameter(fixedTimeStep=ph.dt, numSolverIterations=ph.solver_iterations,
                                    numSubSteps=0, enableConeFriction=1,
                                    deterministicOverlappingPairs=1)
        ground = c.createMultiBody(0, c.createCollisionShape(pybullet.GEOM_PLANE))
        c.changeDynamics(ground, -1, lateralFriction=0.5)
        flags = (pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_USE_SELF_COLLISION
                 | pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT)
        body = c.loadURDF(f.name, basePosition=[0, 0, 0.01815], flags=flags)
    joints = list(range(5))
    kp, tau, speed = ph.dt / 0.02, robot.servo.stall_torque, robot.servo.max_speed
    t0 = time.perf_counter()
    for k in range(steps):
        for j, q in zip(joints, _targets(k), strict=True):
            c.setJointMotorControl2(body, j, pybullet.POSITION_CONTROL, targetPosition=q,
                                    targetVelocity=0.0, positionGain=kp, velocityGain=1.0,
                                    force=tau, maxVelocity=speed)
        c.stepSimulation()
        c.getJointStates(body, joints)
    rate = steps / (time.perf_counter() - t0)
    c.disconnect()
    return rate


def core_loop(steps: int) -> float:
    with TwinCore(TwinConfig(surface=0.5)) as core:
        dt = core.world.dt
        t0 = time.perf_counter()
        for k in range(steps):
            core.command(_targets(k))
            core.advance(dt)
        return steps / (time.perf_counter() - t0)


def core_rtf(seconds: float) -> float:
    with TwinCore(TwinConfig(surface=0.5)) as core:
        t0 = time.perf_counter()
        for k in range(int(seconds / 0.02)):
            core.command(_targets(k * 20))
            core.advance(0.02)
        return seconds / (time.perf_counter() - t0)


def pacing(seconds: float) -> dict[str, float]:
    with TwinCore(TwinConfig(surface=0.5)) as core:
        pacer = Pacer(0.01)
        for k in range(int(seconds / 0.01)):
            core.command(_targets(k * 10))
            core.advance(0.01)
            pacer.wait()
        s = pacer.stats()
    return {'period_s': 0.01, 'ticks': s.ticks, 'overruns': s.overruns,
            'late_p50_ms': s.late_p50 * 1e3, 'late_p99_ms': s.late_p99 * 1e3,
            'late_max_ms': s.late_max * 1e3, 'real_time_factor': s.real_time_factor}


def cpu_per_sim_second(physics: PhysicsConfig, seconds: float = 2.0) -> dict[str, float]:
    """CPU seconds per simulated second, lying flat at rest and moving (core, targets)."""
    with World(physics=physics, surface=0.5) as world:
        world.step(int(physics.rate))                       # settle on the ground
        c0 = time.process_time()
        world.step(int(seconds * physics.rate))
        flat = (time.process_time() - c0) / seconds
    cfg = TwinConfig(surface=0.5, physics_rate=physics.rate,
                     solver_iterations=physics.solver_iterations,
                     solver_residual_threshold=physics.solver_residual_threshold)
    with TwinCore(cfg) as core:
        c0 = time.process_time()
        for k in range(int(seconds / 0.02)):
            core.command(_targets(round(k * 0.02 * PhysicsConfig.rate)))
            core.advance(0.02)
        moving = (time.process_time() - c0) / seconds
    return {'rate_hz': physics.rate, 'solver_iterations': physics.solver_iterations,
            'residual': physics.solver_residual_threshold, 'lying_flat': flat,
            'moving': moving}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--steps', type=int, default=3000, help='physics steps per loop run')
    parser.add_argument('--repeats', type=int, default=3, help='interleaved repeats')
    parser.add_argument('--pace-seconds', type=float, default=5.0, help='pacing run length')
    args = parser.parse_args()
    bare, core = [], []
    for _ in range(args.repeats):
        bare.append(bare_loop(args.steps))
        core.append(core_loop(args.steps))
    b, c = float(np.median(bare)), float(np.median(core))
    ph = PhysicsConfig()
    print(json.dumps({
        'physics': {'rate_hz': ph.rate, 'solver_iterations': ph.solver_iterations},
        'bare_steps_per_s': b, 'core_steps_per_s': c, 'ratio': c / b,
        'core_rtf_50hz_advance_16_rays_20hz': core_rtf(5.0),
        'pacing_100hz': pacing(args.pace_seconds),
        'cpu_per_sim_second': {'experiments': cpu_per_sim_second(PhysicsConfig()),
                               'twin_node': cpu_per_sim_second(REAL_TIME_PHYSICS)}}, indent=2))


if __name__ == '__main__':
    main()
