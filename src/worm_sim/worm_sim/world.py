"""
The PyBullet world: one ``BulletClient`` holding the ground, the robot from its URDF and obstacles.

Pure (pybullet + numpy). DIRECT by default, GUI on request. The one place that talks to PyBullet
(with its client, :mod:`worm_sim.client`, which imports PyBullet without its banner): the servo
model drives the joints through the world's :class:`JointMotors`, the range sensor casts and
draws its rays with :meth:`World.cast_rays` and :meth:`World.draw_line`, the twin reads
:meth:`World.base_odometry`. Every accessor returns a copy (tuples or fresh arrays) so callers
never alias simulator state. Joint order is ``joint_1`` (head end) … ``joint_5``; link order
``link_1`` (head, ``base_link``) … ``link_6`` (tail).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from pathlib import Path
import tempfile
from types import TracebackType

import numpy as np

from worm_description.robot import default_robot, RobotParameters, Surface
from worm_sim.client import Client, connect, pybullet
from worm_sim.errors import ModelError, SimConfigError
from worm_sim.scene import Box, FrictionUse, ground_mu, Scene
from worm_sim.servo import ServoConfig, ServoDriver
from worm_sim.urdf import RANGE_LINK, robot_urdf


__all__ = ['ContactState', 'JointMotors', 'PhysicsConfig', 'REAL_TIME_PHYSICS', 'World',
           'quat_mul', 'quat_rotate']

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


def quat_mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """Hamilton product a ⊗ b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def quat_rotate(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """Rotate vector ``v`` by the unit quaternion ``q`` (x, y, z, w)."""
    x, y, z, w = q
    vx, vy, vz = v
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz,
            vz + w * tz + x * ty - y * tx)


@dataclass(frozen=True)
class PhysicsConfig:
    """Solver settings; defaults from the convergence study in docs/sim.md."""

    rate: float = 1000.0
    solver_iterations: int = 200
    gui: bool = False
    #: The robot's friction; PyBullet multiplies it with the ground's μ.
    robot_friction: float = 1.0
    #: Collisions between non-adjacent links.
    self_collision: bool = True
    #: The solver stops iterating once its residual is below this (PyBullet's default 1e-7).
    solver_residual_threshold: float = 1e-7

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate) and 60.0 <= self.rate <= 20000.0):
            raise SimConfigError(f'physics rate {self.rate} Hz must be in 60..20000')
        if not 1 <= self.solver_iterations <= 1000:
            raise SimConfigError(f'solver_iterations {self.solver_iterations} must be 1..1000')
        if not (math.isfinite(self.robot_friction) and self.robot_friction > 0):
            raise SimConfigError(f'robot_friction {self.robot_friction} must be > 0')
        if not (math.isfinite(self.solver_residual_threshold)
                and 0 < self.solver_residual_threshold <= 1e-2):
            raise SimConfigError(f'solver_residual_threshold {self.solver_residual_threshold} '
                                 'must be in (0, 0.01]')

    @property
    def dt(self) -> float:
        """Physics step [s]."""
        return 1.0 / self.rate


#: The twin node's solver: what keeps real time beside the rest of the stack on two cores
#: (about 1/3 of the default's CPU lying flat; the convergence study in docs/sim.md). The
#: offline experiments (Tables 6.1 and 6.2) keep the converged default above.
REAL_TIME_PHYSICS = PhysicsConfig(rate=500.0, solver_iterations=50, solver_residual_threshold=1e-4)


@dataclass(frozen=True)
class ContactState:
    """Ground contact per link, head first: touching or not, and normal force [N]."""

    touching: tuple[bool, ...]
    normal_force: tuple[float, ...]


class JointMotors:
    """The PyBullet motors of a body's joints, which the servo model (ServoDriver) drives."""

    def __init__(self, client: Client, body: int, joints: Sequence[int]) -> None:
        """The motors of ``joints`` of ``body`` in ``client``."""
        self._client, self._body, self._joints = client, body, list(joints)

    def set_damping(self, damping: float) -> None:
        """Viscous damping [N·m·s/rad] of every joint (PyBullet ``jointDamping``)."""
        for j in self._joints:
            self._client.changeDynamics(self._body, j, jointDamping=damping)

    def hold_positions(self, targets: Sequence[float] | np.ndarray, velocities: Sequence[float],
                       position_gain: float, max_force: float, max_speed: float) -> None:
        """Position motors towards ``targets`` [rad] (velocity gain 1), force and speed bounded."""
        for j, q, v in zip(self._joints, targets, velocities, strict=True):
            # one call per joint: only setJointMotorControl2 takes the speed limit maxVelocity
            self._client.setJointMotorControl2(
                self._body, j, pybullet.POSITION_CONTROL, targetPosition=float(q),
                targetVelocity=float(v), positionGain=position_gain, velocityGain=1.0,
                force=max_force, maxVelocity=max_speed)

    def release(self) -> None:
        """Switch the motors off (velocity motors with no force), for torque control."""
        self._client.setJointMotorControlArray(
            self._body, self._joints, pybullet.VELOCITY_CONTROL, forces=[0.0] * len(self._joints))

    def apply_torques(self, torques: Sequence[float]) -> None:
        """Joint torques [N·m] for the next physics step (PyBullet clears them after it)."""
        self._client.setJointMotorControlArray(
            self._body, self._joints, pybullet.TORQUE_CONTROL, forces=list(torques))


class World:
    """A ground plane, the robot and a scene in one PyBullet client."""

    def __init__(self, robot: RobotParameters | None = None,
                 physics: PhysicsConfig | None = None, surface: str | float | Surface = 'wood',
                 friction: FrictionUse = 'kinetic', scene: Scene | None = None,
                 servo: ServoConfig | None = None) -> None:
        """Build the world; ``surface`` is a Table 6.2 preset, a Surface or a μ."""
        self.robot = robot or default_robot()
        self.physics = physics or PhysicsConfig()
        self.scene = scene or Scene()
        self.ground_mu = ground_mu(surface, friction)
        self.client = connect(self.physics.gui)
        self._tmp = tempfile.TemporaryDirectory(prefix='worm_sim_')
        self._steps = 0
        try:
            self._build(servo or ServoConfig())
        except pybullet.error as err:
            self.close()
            raise ModelError(f'cannot build the world: {err}') from err

    def _build(self, servo: ServoConfig) -> None:
        c, ph = self.client, self.physics
        c.setGravity(0.0, 0.0, -self.robot.gravity)
        c.setPhysicsEngineParameter(fixedTimeStep=ph.dt, numSolverIterations=ph.solver_iterations,
                                    numSubSteps=0, enableConeFriction=1,
                                    deterministicOverlappingPairs=1,
                                    solverResidualThreshold=ph.solver_residual_threshold)
        self.ground = self._make_ground()
        urdf = Path(self._tmp.name) / 'worm.urdf'
        urdf.write_text(robot_urdf(self.robot), encoding='utf-8')
        flags = pybullet.URDF_USE_INERTIA_FROM_FILE
        if ph.self_collision:
            flags |= (pybullet.URDF_USE_SELF_COLLISION
                      | pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT)
        self.body = c.loadURDF(str(urdf), basePosition=[0, 0, self._rest_height()], flags=flags)
        info = [c.getJointInfo(self.body, j) for j in range(c.getNumJoints(self.body))]
        names = [i[1].decode() for i in info]
        self.joint_indices = tuple(names.index(n) for n in self.robot.joint_names)
        self.range_link = [i[12].decode() for i in info].index(RANGE_LINK)
        self._links = (-1, *self.joint_indices)  # link_i+1 is the child of joint_i
        for link in (-1, *range(len(names))):
            c.changeDynamics(self.body, link, lateralFriction=ph.robot_friction,
                             spinningFriction=0.0, rollingFriction=0.0, restitution=0.0)
        self.obstacles = {box.name: self._make_box(box) for box in self.scene.obstacles}
        self.servo = ServoDriver(JointMotors(c, self.body, self.joint_indices),
                                 len(self.joint_indices), ph.dt, self.robot.servo.max_speed,
                                 self.robot.servo.stall_torque, servo)
        self.servo.command_positions([0.0] * self.robot.n_joints)
        self._inv_inertial = c.invertTransform(*c.getDynamicsInfo(self.body, -1)[3:5])
        self._masses = np.array([c.getDynamicsInfo(self.body, i)[0] for i in self._links])

    def _rest_height(self) -> float:
        return max(link.size[2] for link in self.robot.links) / 2

    def _make_ground(self) -> int:
        c = self.client
        shape = c.createCollisionShape(pybullet.GEOM_PLANE)
        visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=[5, 5, 0.0005],
                                     visualFramePosition=[0, 0, -0.0005],
                                     rgbaColor=[0.75, 0.65, 0.5, 1])
        ground = c.createMultiBody(0, shape, visual)
        c.changeDynamics(ground, -1, lateralFriction=self.ground_mu, restitution=0.0,
                         spinningFriction=0.0, rollingFriction=0.0)
        return int(ground)

    def _make_box(self, box: Box) -> int:
        c = self.client
        half = [s / 2 for s in box.size]
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=box.rgba)
        body = c.createMultiBody(box.mass, shape, visual, basePosition=box.position,
                                 baseOrientation=c.getQuaternionFromEuler([0, 0, box.yaw]))
        c.changeDynamics(body, -1, lateralFriction=box.mu)
        return int(body)

    # -- time ---------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Physics step [s]."""
        return self.physics.dt

    @property
    def time(self) -> float:
        """Simulated time since construction or reset [s]."""
        return self._steps * self.physics.dt

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps."""
        for _ in range(n):
            self.servo.before_step()
            self.client.stepSimulation()
        self._steps += n

    def reset(self, positions: Sequence[float] | np.ndarray | None = None) -> None:
        """Put the robot back at the origin, lying flat, joints at ``positions`` (default 0)."""
        q = [0.0] * self.robot.n_joints if positions is None else [float(v) for v in positions]
        self.client.resetBasePositionAndOrientation(
            self.body, [0, 0, self._rest_height()], [0, 0, 0, 1])
        self.client.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0])
        for j, qj in zip(self.joint_indices, q, strict=True):
            self.client.resetJointState(self.body, j, qj, 0.0)
        self.servo.command_positions(q)
        self._steps = 0

    # -- joints -------------------------------------------------------------------------------
    def joint_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions [rad], velocities [rad/s] and applied motor torques [N·m] of the joints."""
        states = self.client.getJointStates(self.body, self.joint_indices)
        arr = np.array([(s[0], s[1], s[3]) for s in states], dtype=float)
        return arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy()

    def joint_positions(self) -> np.ndarray:
        """Joint positions [rad], head end first."""
        return self.joint_states()[0]

    def joint_velocities(self) -> np.ndarray:
        """Joint velocities [rad/s], head end first."""
        return self.joint_states()[1]

    # -- body ---------------------------------------------------------------------------------
    def _base_frame(self) -> tuple[Vector, Quaternion, Vector]:
        """base_link origin, its quaternion and the COM position, from one PyBullet call."""
        com_pos, com_orn = self.client.getBasePositionAndOrientation(self.body)
        t, q = self._inv_inertial
        ox, oy, oz = quat_rotate(com_orn, t)
        origin = (com_pos[0] + ox, com_pos[1] + oy, com_pos[2] + oz)
        return origin, quat_mul(com_orn, q), (com_pos[0], com_pos[1], com_pos[2])

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Position and quaternion (x, y, z, w) of ``base_link``'s frame (head tip) in world."""
        origin, orn, _ = self._base_frame()
        return np.array(origin), np.array(orn)

    def _base_motion(self) -> tuple[Vector, Quaternion, Vector, Vector]:
        """base_link's origin, quaternion, origin velocity and angular velocity, in world."""
        lin, ang = self.client.getBaseVelocity(self.body)
        origin, orn, com = self._base_frame()
        arm = [o - c for o, c in zip(origin, com, strict=True)]
        wx, wy, wz = ang
        v = (lin[0] + wy * arm[2] - wz * arm[1], lin[1] + wz * arm[0] - wx * arm[2],
             lin[2] + wx * arm[1] - wy * arm[0])
        return origin, orn, v, (wx, wy, wz)

    def base_twist(self) -> tuple[np.ndarray, np.ndarray]:
        """Velocity of ``base_link``'s origin and angular velocity in world [m/s, rad/s]."""
        _, _, v, w = self._base_motion()
        return np.array(v), np.array(w)

    def base_odometry(self) -> tuple[Vector, Quaternion, Vector, Vector]:
        """
        Odometry of ``base_link``: its pose in world (odom) and its twist in ``base_link``.

        Position [m], quaternion (x, y, z, w), the origin's velocity [m/s] and the angular
        velocity [rad/s], both expressed in ``base_link`` as nav_msgs/Odometry carries them.
        """
        origin, orn, v, w = self._base_motion()
        inv = (-orn[0], -orn[1], -orn[2], orn[3])
        return origin, orn, quat_rotate(inv, v), quat_rotate(inv, w)

    def link_frames(self) -> np.ndarray:
        """World positions (6 × 3) of the links' frame origins (head tip, then joint axes)."""
        states = self.client.getLinkStates(self.body, self.joint_indices,
                                           computeForwardKinematics=1)
        return np.vstack([self.base_pose()[0], [s[4] for s in states]])

    def head_position(self) -> np.ndarray:
        """World position of the head tip (``base_link``'s origin)."""
        return self.base_pose()[0]

    def tail_position(self) -> np.ndarray:
        """World position of the tail end: ``link_6``'s frame shifted by −l along its x."""
        s = self.client.getLinkState(self.body, self.joint_indices[-1], computeForwardKinematics=1)
        rot = np.array(self.client.getMatrixFromQuaternion(s[5])).reshape(3, 3)
        return np.asarray(np.array(s[4]) + rot @ np.array([-self.robot.pitch, 0.0, 0.0]),
                          dtype=float)

    def centre_of_mass(self) -> np.ndarray:
        """World position of the robot's centre of mass."""
        base = self.client.getBasePositionAndOrientation(self.body)[0]
        states = self.client.getLinkStates(self.body, self.joint_indices)
        coms = np.vstack([base, [s[0] for s in states]])
        return np.asarray((self._masses @ coms) / self._masses.sum(), dtype=float)

    def contacts(self) -> ContactState:
        """Which links touch the ground, and the normal force on each [N]."""
        force = [0.0] * len(self._links)
        for point in self.client.getContactPoints(bodyA=self.body, bodyB=self.ground):
            link = point[3]
            if link in self._links:
                force[self._links.index(link)] += point[9]
        return ContactState(tuple(f > 0.0 for f in force), tuple(force))

    # -- rays and drawing ---------------------------------------------------------------------
    def cast_rays(self, starts: Sequence[Sequence[float]], ends: Sequence[Sequence[float]],
                  link: int) -> tuple[tuple[int, float], ...]:
        """
        Cast rays from ``starts`` to ``ends`` [m], fixed in the frame of the robot's ``link``.

        Per ray, the body it hits first (−1 for none) and where, as a fraction of its length.
        """
        hits = self.client.rayTestBatch(starts, ends, parentObjectUniqueId=self.body,
                                        parentLinkIndex=link, numThreads=1)
        return tuple((int(h[0]), float(h[2])) for h in hits)

    def draw_line(self, start: Sequence[float], end: Sequence[float], rgb: Sequence[float],
                  width: float, link: int, replace: int = -1) -> int:
        """
        A GUI debug line in the frame of the robot's ``link``; its id (``replace``: one to redraw).

        Without a GUI PyBullet ignores it.
        """
        return int(self.client.addUserDebugLine(
            list(start), list(end), list(rgb), width, parentObjectUniqueId=self.body,
            parentLinkIndex=link, replaceItemUniqueId=replace))

    # -- lifetime -----------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the client and remove the temporary URDF."""
        try:
            self.client.disconnect()
        except pybullet.error:
            pass
        self._tmp.cleanup()

    def __enter__(self) -> World:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
