"""
The twin core's settings: one frozen, validated dataclass (the node maps its parameters onto it).

Modes: ``sim`` (the sim is the robot), ``shadow`` (follows measured joint states), ``twin`` (runs
the hardware's commands and reports divergence). Bad values raise SimConfigError with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from enum import Enum
import math
from typing import Any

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


#: The :class:`TwinConfig` fields a running core takes (:meth:`TwinCore.reconfigure`); the
#: others shape the world, and changing them means building it again.
RUNTIME_FIELDS = frozenset({'shadow_time_constant', 'divergence_threshold', 'divergence_window'})


@dataclass(frozen=True)
class TwinConfig:
    """Everything the twin core needs besides the robot parameters."""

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
