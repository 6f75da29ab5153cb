"""
The thesis' locomotion experiments in the PyBullet world (Tables 6.1 and 6.2).

A run plays the gait from worm_gait (home → A → B → home, cubic transitions, joint-uniform as in
the thesis or anchored, see worm_gait.transitions) through the servo model at the physics rate
and records, at the end of every cycle, the x of the head tip, the tail end and the centre of
mass. All lengths in m; the tables print cm like the thesis. The solver study that chose the
physics settings is :mod:`worm_sim.convergence`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_description.robot import default_robot, RobotParameters, Surface, SURFACES
from worm_gait.cycle import plan_cycle
from worm_gait.gaits import shift_extension
from worm_gait.transitions import Transition
from worm_sim.scene import FrictionUse
from worm_sim.world import PhysicsConfig, World


__all__ = ['GaitRun', 'ISAAC_TABLE_6_1', 'StepRow', 'SurfaceRow', 'THESIS_TABLE_6_2',
           'kinematic_bound', 'mean_abs_error', 'run_gait', 'steps_table', 'surfaces_table']

#: Table 6.1 (Isaac Sim, thesis): η desired [cm] → η actual [cm].
ISAAC_TABLE_6_1: dict[float, float] = {
    0.2: 0.219, 0.8: 0.786, 1.0: 1.008, 2.0: 1.977, 3.0: 3.087, 4.0: 4.000, 5.0: 5.005,
    10.0: 10.142, 12.0: 11.989, 15.0: 15.016, 20.0: 20.314}
#: Table 6.2 (η = 2 cm): surface → (Isaac Sim actual, real actual) [cm].
THESIS_TABLE_6_2: dict[str, tuple[float, float]] = {
    'wood': (1.6, 4.0), 'paper': (2.4, 9.0), 'rugged_fabric': (2.33, 5.0),
    'smooth_fabric': (2.35, 3.7)}


@dataclass(frozen=True)
class GaitRun:
    """Per-cycle x displacement [m] of head, tail and centre of mass; or why it did not run."""

    step: float
    theta: float
    head: tuple[float, ...]
    tail: tuple[float, ...]
    centre: tuple[float, ...]
    peak_torque: float
    peak_tracking_error: float
    success: bool
    reason: str = ''

    @property
    def mean_head(self) -> float:
        """Mean head displacement per cycle [m] (nan without cycles)."""
        return float(np.mean(self.head)) if self.head else math.nan


def kinematic_bound(step: float, pitch: float) -> float:
    """η plus the A → B extension [m]: the most a rigid chain on two anchors moves per cycle."""
    theta = math.acos(1.0 - step / (2.0 * pitch))
    return step + shift_extension(theta, pitch)


def run_gait(step: float, surface: str | float | Surface = 'wood', cycles: int = 5,
             phase_time: float = 1.0, physics: PhysicsConfig | None = None,
             friction: FrictionUse = 'kinetic', robot: RobotParameters | None = None,
             settle: float = 0.2, transition: Transition = Transition.JOINT) -> GaitRun:
    """Play ``cycles`` head-forward cycles of step ``step`` [m] and measure them."""
    robot = robot or default_robot()
    plan = plan_cycle(step, phase_time, robot, transition=transition)
    if not plan.success or plan.trajectory is None:
        return GaitRun(step, math.nan, (), (), (), 0.0, 0.0, False, plan.reason)
    traj = plan.trajectory
    with World(robot, physics, surface, friction) as world:
        rate = world.physics.rate
        world.step(int(round(settle * rate)))
        n = int(round(traj.duration * rate))
        marks = [_marks(world)]
        peak_tau = peak_err = 0.0
        for _ in range(cycles):
            for k in range(1, n + 1):
                q, _, _ = traj.sample(k / rate)
                world.servo.command_positions(q)
                world.step()
                pos, _, tau = world.joint_states()
                peak_tau = max(peak_tau, float(np.max(np.abs(tau))))
                peak_err = max(peak_err, float(np.max(np.abs(pos - q))))
            marks.append(_marks(world))
    d = np.diff(np.array(marks), axis=0)
    return GaitRun(step, plan.hump_angle, tuple(d[:, 0]), tuple(d[:, 1]), tuple(d[:, 2]),
                   peak_tau, peak_err, True)


def _marks(world: World) -> tuple[float, float, float]:
    return (float(world.head_position()[0]), float(world.tail_position()[0]),
            float(world.centre_of_mass()[0]))


@dataclass(frozen=True)
class SurfaceRow:
    """Table 6.2 in the sim: per-cycle displacement [m] with μk, the μs run and the bound."""

    surface: str
    mu_static: float
    mu_kinetic: float
    head: float
    tail: float
    centre: float
    head_at_mu_static: float
    kinematic_bound: float
    isaac: float
    real: float


def surfaces_table(step: float = 0.02, cycles: int = 5, phase_time: float = 1.0,
                   physics: PhysicsConfig | None = None,
                   transition: Transition = Transition.JOINT) -> list[SurfaceRow]:
    """Run every Table 6.2 surface with μk and, as the sensitivity band, with μs."""
    robot = default_robot()
    rows = []
    for name, s in SURFACES.items():
        kin = run_gait(step, name, cycles, phase_time, physics, 'kinetic', robot,
                       transition=transition)
        sta = run_gait(step, name, cycles, phase_time, physics, 'static', robot,
                       transition=transition)
        isaac, real = THESIS_TABLE_6_2.get(name, (math.nan, math.nan))
        rows.append(SurfaceRow(name, s.mu_static, s.mu_kinetic, kin.mean_head,
                               float(np.mean(kin.tail)), float(np.mean(kin.centre)),
                               sta.mean_head, kinematic_bound(step, robot.pitch),
                               isaac / 100, real / 100))
    return rows


@dataclass(frozen=True)
class StepRow:
    """Table 6.1 in the sim: achieved displacement per cycle and error [m], or why not."""

    desired: float
    theta: float
    actual: float
    error: float
    isaac_actual: float
    isaac_error: float
    reason: str = ''


def steps_table(surface: str | float = 'wood', cycles: int = 3, phase_time: float = 1.0,
                physics: PhysicsConfig | None = None,
                transition: Transition = Transition.JOINT,
                robot: RobotParameters | None = None) -> list[StepRow]:
    """Every η of Table 6.1 on ``surface``; rows the joints cannot reach carry the reason."""
    rows = []
    for desired_cm, isaac_cm in ISAAC_TABLE_6_1.items():
        eta = desired_cm / 100
        run = run_gait(eta, surface, cycles, phase_time, physics, robot=robot,
                       transition=transition)
        actual = run.mean_head
        rows.append(StepRow(eta, run.theta, actual, actual - eta, isaac_cm / 100,
                            (isaac_cm - desired_cm) / 100, run.reason))
    return rows


def mean_abs_error(rows: list[StepRow]) -> tuple[float, float]:
    """Mean |error| [m] of ours and of Isaac Sim over the rows we could run."""
    ran = [r for r in rows if not r.reason]
    if not ran:
        return math.nan, math.nan
    return (float(np.mean([abs(r.error) for r in ran])),
            float(np.mean([abs(r.isaac_error) for r in ran])))
