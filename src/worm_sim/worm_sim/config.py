"""
The twin's configuration: one frozen, validated dataclass, the core's and the node's.

Modes: ``sim`` (the sim is the robot), ``shadow`` (follows measured joint states), ``twin`` (runs
the hardware's commands and reports divergence). The core reads the world, mode and servo fields;
the node also its loop and output fields (``joint_names`` … ``publish_tf``); the world's and the
servo's own settings are the narrower :class:`PhysicsConfig` and :class:`ServoConfig` derived
from it. Bad values raise SimConfigError with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from enum import Enum
import math
from typing import Any

from worm_description.checks import check_joint_names, check_rate
from worm_description.errors import ParameterError
from worm_description.robot import default_robot, RobotParameters
from worm_sim.errors import SceneError, SimConfigError
from worm_sim.scene import ground_mu, Scene
from worm_sim.sensor import RangeSensorConfig
from worm_sim.servo import ServoConfig
from worm_sim.world import PhysicsConfig, REAL_TIME_PHYSICS


__all__ = ['RUNTIME_FIELDS', 'ControlKind', 'TwinConfig', 'TwinMode']


class TwinMode(str, Enum):
    """What the twin does with the robot's data."""

    SIM = 'sim'
    SHADOW = 'shadow'
    TWIN = 'twin'


class ControlKind(str, Enum):
    """How joint commands are read: servo position targets, or joint torques (sim only)."""

    SERVO = 'servo'
    TORQUE = 'torque'


def _enum(kind: type[Enum], value: Any, what: str) -> Any:
    try:
        return kind(value)
    except ValueError:
        allowed = ', '.join(str(m.value) for m in kind)
        raise SimConfigError(f'{what} {value!r} must be one of: {allowed}') from None


#: The :class:`TwinConfig` fields that may change while the twin runs: three the core takes
#: (:meth:`TwinCore.reconfigure`) and three of the node's loop; the others shape the world or the
#: node's outputs, and changing them means building them again.
RUNTIME_FIELDS = frozenset({'shadow_time_constant', 'divergence_threshold', 'divergence_window',
                            'publish_rate', 'diagnostics_rate', 'max_catch_up'})


@dataclass(frozen=True)
class TwinConfig:
    """Everything the twin runs on: the world, the mode, the servo model, the node's loop."""

    mode: TwinMode = TwinMode.SIM
    control: ControlKind = ControlKind.SERVO
    #: A Table 6.2 preset name or a Coulomb μ.
    surface: str | float = 'wood'
    friction: str = 'kinetic'
    scene: Scene = field(default_factory=Scene)
    physics_rate: float = REAL_TIME_PHYSICS.rate
    solver_iterations: int = REAL_TIME_PHYSICS.solver_iterations
    solver_residual_threshold: float = REAL_TIME_PHYSICS.solver_residual_threshold
    gui: bool = False
    sensor: RangeSensorConfig = field(default_factory=RangeSensorConfig)
    servo_time_constant: float = 0.02
    #: Latency [s] from a position command's stamp to the servo setpoint (0: at once).
    servo_delay: float = 0.0
    #: Servo speed limit [rad/s]; 0 for the rated ``robot.servo.max_speed``.
    servo_max_speed: float = 0.0
    #: Shadow mode: time constant [s] with which the sim joints follow the measured ones.
    shadow_time_constant: float = 0.005
    #: WARN when the RMS joint error over the window exceeds this [rad].
    divergence_threshold: float = 0.05
    divergence_window: float = 2.0
    seed: int = 0
    #: The node's joint names, head end first (the robot parameters take them).
    joint_names: tuple[str, ...] = default_robot().joint_names
    #: True: paced to the node clock; False: as fast as possible, publishing /clock.
    real_time: bool = True
    #: Control/publish rate [Hz]: one timer tick advances the physics and publishes.
    #: The bus node reads the servos at 50 Hz: a twin publishing faster only costs CPU.
    publish_rate: float = 50.0
    #: /diagnostics rate [Hz]; its period is also the window of the loop's statistics.
    diagnostics_rate: float = 1.0
    #: Real time: a backlog beyond this [s] is dropped (counted) instead of run in one tick.
    #: A stall of the process shorter than this is caught up, not dropped: on a busy machine
    #: stalls of 0.1-0.3 s happen, and dropped time leaves the twin behind the robot for good.
    max_catch_up: float = 0.5
    publish_tf: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, 'mode', _enum(TwinMode, self.mode, 'mode'))
        object.__setattr__(self, 'control', _enum(ControlKind, self.control, 'control'))
        if self.control is ControlKind.TORQUE and self.mode is TwinMode.SHADOW:
            raise SimConfigError('control torque is not available in mode shadow '
                                 '(shadow follows measured positions)')
        try:
            ground_mu(self.surface, self.friction)  # type: ignore[arg-type]
        except SceneError as err:
            raise SimConfigError(str(err)) from err
        if not isinstance(self.scene, Scene):
            raise SimConfigError(f'scene must be a Scene, got {type(self.scene).__name__}')
        if not isinstance(self.sensor, RangeSensorConfig):
            raise SimConfigError(f'sensor must be a RangeSensorConfig, got {self.sensor!r}')
        _ = (self.physics, self.servo)  # their own __post_init__ validates
        if not (isinstance(self.servo_delay, (int, float)) and 0 <= self.servo_delay <= 1.0):
            raise SimConfigError(f'servo_delay {self.servo_delay!r} must be in 0..1 s')
        for name in ('shadow_time_constant', 'divergence_threshold', 'divergence_window'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise SimConfigError(f'{name} {value!r} must be a finite number > 0')
        self._check_node()

    def _check_node(self) -> None:
        object.__setattr__(self, 'joint_names', tuple(self.joint_names))
        check_joint_names(self.joint_names, SimConfigError)
        _ = self.robot  # the robot parameters take the names (one per joint)
        check_rate('publish_rate', self.publish_rate, 1000.0, SimConfigError)
        check_rate('diagnostics_rate', self.diagnostics_rate, 100.0, SimConfigError)
        if not (math.isfinite(self.max_catch_up) and self.max_catch_up >= 1 / self.publish_rate):
            raise SimConfigError(f'max_catch_up {self.max_catch_up} s must be at least one '
                                 f'publish period ({1 / self.publish_rate:g} s)')
        if self.publish_rate > self.physics_rate:
            raise SimConfigError(f'publish_rate {self.publish_rate} Hz must not exceed '
                                 f'physics_rate {self.physics_rate} Hz')

    @property
    def robot(self) -> RobotParameters:
        """The robot parameters with this configuration's joint names."""
        try:
            return default_robot().with_overrides({'joint_names': list(self.joint_names)})
        except ParameterError as err:
            raise SimConfigError(str(err)) from err

    @property
    def diagnostics_period(self) -> float:
        """The /diagnostics period [s], and the length of the loop's statistics window."""
        return 1.0 / self.diagnostics_rate

    @property
    def physics(self) -> PhysicsConfig:
        """The world's solver settings."""
        return PhysicsConfig(rate=self.physics_rate, solver_iterations=self.solver_iterations,
                             gui=self.gui,
                             solver_residual_threshold=self.solver_residual_threshold)

    @property
    def servo(self) -> ServoConfig:
        """The servo model's settings."""
        return ServoConfig(time_constant=self.servo_time_constant, max_speed=self.servo_max_speed)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> TwinConfig:
        """
        Build from flat parameters, e.g. a node's.

        Keys: the fields above, ``scene`` as a dict or YAML text, and ``sensor.<field>`` for
        the range sensor. Unknown keys are refused.
        """
        own = {f.name for f in fields(cls)}
        sensor_keys = {f'sensor.{f.name}' for f in fields(RangeSensorConfig)}
        unknown = set(values) - own - sensor_keys
        if unknown:
            raise SimConfigError(f'unknown twin parameter(s): {", ".join(sorted(unknown))}')
        kwargs = {k: v for k, v in values.items() if k in own and k not in ('scene', 'sensor')}
        scene = values.get('scene')
        try:
            if isinstance(scene, str):
                kwargs['scene'] = Scene.from_yaml(scene) if scene.strip() else Scene()
            elif scene is not None:
                kwargs['scene'] = scene if isinstance(scene, Scene) else Scene.from_dict(scene)
        except SceneError as err:
            raise SimConfigError(f'scene: {err}') from err
        sensor = {k.split('.', 1)[1]: v for k, v in values.items() if k in sensor_keys}
        kwargs['sensor'] = replace(RangeSensorConfig(), **sensor)
        return cls(**kwargs)
