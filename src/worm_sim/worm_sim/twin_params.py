"""
The twin node's parameters: one table, mapped onto :class:`TwinConfig` and :class:`NodeSettings`.

Pure (no ROS imports). Defaults come from the core's dataclasses, so this module restates no
number. ``surface`` is a Table 6.2 preset name or a μ (a number, or a string holding one);
``scene`` is a YAML file path or inline YAML; ``sensor.<field>`` are the range sensor's fields.
Read-only parameters shape the world (changing them would rebuild it and reset the robot); the
others may change at run time and are validated by building the configuration again.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
import math
from pathlib import Path
from typing import Any

from worm_description.errors import ParameterError
from worm_description.robot import default_robot, RobotParameters
from worm_sim.config import TwinConfig, TwinMode
from worm_sim.errors import SimConfigError
from worm_sim.sensor import RangeSensorConfig


__all__ = ['NodeSettings', 'ParamSpec', 'PARAMETERS', 'RUNTIME', 'build', 'rebuild',
           'topic_names']


@dataclass(frozen=True)
class NodeSettings:
    """The node's own settings (the rest goes to the core's TwinConfig)."""

    joint_names: tuple[str, ...] = default_robot().joint_names
    #: True: paced to the node clock; False: as fast as possible, publishing /clock.
    real_time: bool = True
    #: Control/publish rate [Hz]: one timer tick advances the physics and publishes.
    #: The bus node reads the servos at 50 Hz: a twin publishing faster only costs CPU.
    publish_rate: float = 50.0
    diagnostics_rate: float = 1.0
    #: Real time: a backlog beyond this [s] is dropped (counted) instead of run in one tick.
    #: A stall of the process shorter than this is caught up, not dropped: on a busy machine
    #: stalls of 0.1-0.3 s happen, and dropped time leaves the twin behind the robot for good.
    max_catch_up: float = 0.5
    publish_tf: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, 'joint_names', tuple(self.joint_names))
        names = self.joint_names
        if not names or not all(isinstance(n, str) and n for n in names) \
                or len(set(names)) != len(names):
            raise SimConfigError(f'joint_names {list(names)} must be unique non-empty names')
        for name, top in (('publish_rate', 1000.0), ('diagnostics_rate', 100.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= top):
                raise SimConfigError(f'{name} {value} Hz must be in (0, {top:g}]')
        if not (math.isfinite(self.max_catch_up) and self.max_catch_up >= 1 / self.publish_rate):
            raise SimConfigError(f'max_catch_up {self.max_catch_up} s must be at least one '
                                 f'publish period ({1 / self.publish_rate:g} s)')


@dataclass(frozen=True)
class ParamSpec:
    """One declared parameter: name, default, description, whether it may change at run time."""

    name: str
    default: Any
    description: str
    runtime: bool = False
    #: Accept any type (``surface``: a name or a number).
    dynamic: bool = False


_T, _S, _N = TwinConfig(), RangeSensorConfig(), NodeSettings()

_CORE = [
    ParamSpec('mode', _T.mode.value, 'sim (the sim is the robot), shadow (follows measured '
              'joint_states) or twin (runs the commands, reports divergence)'),
    ParamSpec('control', _T.control.value, 'joint_commands carry servo positions or, in sim '
              'and twin, torque efforts'),
    ParamSpec('surface', _T.surface, 'ground: a Table 6.2 preset (wood, paper, rugged_fabric, '
              'smooth_fabric) or a Coulomb mu', dynamic=True),
    ParamSpec('friction', _T.friction, "which mu of a preset: 'kinetic' or 'static'"),
    ParamSpec('scene', '', 'obstacles: a .yaml file path or inline YAML '
              '({obstacles: [...], walls: [...]}); empty for none'),
    ParamSpec('physics_rate', _T.physics_rate, 'physics steps per second [Hz], 60..20000'),
    ParamSpec('solver_iterations', _T.solver_iterations, 'PyBullet solver iterations, 1..1000'),
    ParamSpec('solver_residual_threshold', _T.solver_residual_threshold,
              'PyBullet solver residual threshold: it stops iterating below it, (0, 0.01]'),
    ParamSpec('gui', _T.gui, 'open the PyBullet GUI (needs a display); false: headless DIRECT'),
    ParamSpec('servo_time_constant', _T.servo_time_constant, 'servo response time constant [s]'),
    ParamSpec('servo_delay', _T.servo_delay, 'latency from a position command to the servo '
              'setpoint [s], 0..1 (worm bag calibrate fits it)'),
    ParamSpec('servo_max_speed', _T.servo_max_speed, 'servo speed limit [rad/s]; 0 for the '
              'rated speed of the robot parameters'),
    ParamSpec('shadow_time_constant', _T.shadow_time_constant,
              'shadow: time constant with which the joints follow the measurement [s]',
              runtime=True),
    ParamSpec('divergence_threshold', _T.divergence_threshold,
              'twin: WARN when the window RMS joint error exceeds this [rad]', runtime=True),
    ParamSpec('divergence_window', _T.divergence_window, 'twin: divergence window [s]',
              runtime=True),
    ParamSpec('seed', _T.seed, 'seed of the range noise'),
]
_SENSOR = [
    ParamSpec('sensor.field_of_view', _S.field_of_view, 'range: full cone angle [rad]'),
    ParamSpec('sensor.ray_count', _S.ray_count, 'range: rays cast per reading'),
    ParamSpec('sensor.min_range', _S.min_range, 'range: minimum range [m]'),
    ParamSpec('sensor.max_range', _S.max_range, 'range: maximum range [m]'),
    ParamSpec('sensor.rate', _S.rate, 'range: readings per second [Hz]'),
    ParamSpec('sensor.mount_xyz', list(_S.mount_xyz), 'range: offset from range_link [m]'),
    ParamSpec('sensor.mount_pitch', _S.mount_pitch, 'range: pitch down from range_link [rad]'),
    ParamSpec('sensor.noise', _S.noise, 'range: Gaussian noise sigma [m]'),
]
_NODE = [
    ParamSpec('joint_names', list(_N.joint_names), 'joint names, head end first'),
    ParamSpec('real_time', _N.real_time, 'true: real-time pacing on the node clock; false: as '
              'fast as possible, publishing /clock'),
    ParamSpec('publish_rate', _N.publish_rate, 'physics-advance and publish rate [Hz]',
              runtime=True),
    ParamSpec('diagnostics_rate', _N.diagnostics_rate, '/diagnostics rate [Hz]', runtime=True),
    ParamSpec('max_catch_up', _N.max_catch_up, 'real time: largest backlog run in one tick [s]; '
              'more is dropped and counted', runtime=True),
    ParamSpec('publish_tf', _N.publish_tf, 'publish odom -> base_link on /tf'),
]
#: Every parameter of the node, in declaration order.
PARAMETERS: tuple[ParamSpec, ...] = tuple(_CORE + _SENSOR + _NODE)
#: Names that may change at run time.
RUNTIME = frozenset(p.name for p in PARAMETERS if p.runtime)
_NODE_NAMES = {f.name for f in fields(NodeSettings)}


def _surface(value: Any) -> str | float:
    if isinstance(value, bool):
        raise SimConfigError(f'surface {value!r} must be a preset name or a number')
    if isinstance(value, (int, float)):
        return float(value)
    text = str(value).strip()
    try:
        return float(text)
    except ValueError:
        return text


def _scene(value: Any) -> Any:
    text = str(value)
    looks_like_path = '\n' not in text and text.strip().endswith(('.yaml', '.yml'))
    if looks_like_path:
        try:
            return Path(text.strip()).read_text(encoding='utf-8')
        except OSError as err:
            raise SimConfigError(f'scene file {text!r}: {err.strerror}') from err
    return text


def build(values: Mapping[str, Any]) -> tuple[NodeSettings, TwinConfig, RobotParameters]:
    """The settings, core configuration and robot for flat parameter ``values``."""
    node = {k: v for k, v in values.items() if k in _NODE_NAMES}
    core = {k: v for k, v in values.items() if k not in _NODE_NAMES}
    settings = NodeSettings(**node)
    if 'surface' in core:
        core['surface'] = _surface(core['surface'])
    if 'scene' in core:
        core['scene'] = _scene(core['scene'])
    if 'sensor.mount_xyz' in core:
        core['sensor.mount_xyz'] = tuple(float(v) for v in core['sensor.mount_xyz'])
    try:
        config = TwinConfig.from_mapping(core)
        robot = default_robot().with_overrides({'joint_names': list(settings.joint_names)})
    except (ParameterError, TypeError) as err:
        raise SimConfigError(str(err)) from err
    return settings, config, robot


def rebuild(config: TwinConfig, values: Mapping[str, Any]) -> TwinConfig:
    """``config`` with the run-time parameters among ``values`` replaced (validated)."""
    changes = {k: v for k, v in values.items() if k in RUNTIME and k not in _NODE_NAMES}
    return replace(config, **changes)


def topic_names(mode: TwinMode) -> dict[str, str]:
    """Relative topic of each output for ``mode``: joints, odom (and whether joints go out)."""
    if mode is TwinMode.SIM:
        return {'joints': 'joint_states', 'odom': 'odom'}
    if mode is TwinMode.SHADOW:
        return {'joints': 'twin/joint_states', 'odom': 'odom'}
    return {'joints': 'twin/joint_states', 'odom': 'twin/odom'}
