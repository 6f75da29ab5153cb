"""
The twin node's parameters: one table, mapped onto :class:`TwinConfig` and :class:`NodeSettings`.

Pure (no ROS imports). Defaults come from the core's dataclasses, so this module restates no
number. ``surface`` is a Table 6.2 preset name or a μ (a number, or a string holding one);
``scene`` is a YAML file path or inline YAML; ``sensor.<field>`` are the range sensor's fields.
Read-only parameters shape the world (changing them would rebuild it and reset the robot); the
others (the core's :data:`~worm_sim.config.RUNTIME_FIELDS` and three of the node's own) may
change at run time and are validated by building the configuration again (:func:`update`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
import math
from pathlib import Path
from typing import Any

from worm_common.parameters import ParameterSpec, specs_for
from worm_description.checks import check_joint_names, check_rate
from worm_description.errors import ParameterError
from worm_description.robot import default_robot, RobotParameters
from worm_sim.config import RUNTIME_FIELDS, TwinConfig, TwinMode
from worm_sim.errors import SimConfigError
from worm_sim.sensor import RangeSensorConfig


__all__ = ['NodeSettings', 'PARAMETERS', 'RUNTIME', 'build', 'output_topics', 'rebuild',
           'startup_line', 'update']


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
        check_joint_names(self.joint_names, SimConfigError)
        check_rate('publish_rate', self.publish_rate, 1000.0, SimConfigError)
        check_rate('diagnostics_rate', self.diagnostics_rate, 100.0, SimConfigError)
        if not (math.isfinite(self.max_catch_up) and self.max_catch_up >= 1 / self.publish_rate):
            raise SimConfigError(f'max_catch_up {self.max_catch_up} s must be at least one '
                                 f'publish period ({1 / self.publish_rate:g} s)')


_CORE_DESCRIPTIONS = {
    'mode': 'sim (the sim is the robot), shadow (follows measured joint_states) or twin (runs '
            'the commands, reports divergence)',
    'control': 'joint_commands carry servo positions or, in sim and twin, torque efforts',
    'surface': 'ground: a Table 6.2 preset (wood, paper, rugged_fabric, smooth_fabric) or a '
               'Coulomb mu',
    'friction': "which mu of a preset: 'kinetic' or 'static'",
    'scene': 'obstacles: a .yaml file path or inline YAML ({obstacles: [...], walls: [...]}); '
             'empty for none',
    'physics_rate': 'physics steps per second [Hz], 60..20000',
    'solver_iterations': 'PyBullet solver iterations, 1..1000',
    'solver_residual_threshold': 'PyBullet solver residual threshold: it stops iterating below '
                                 'it, (0, 0.01]',
    'gui': 'open the PyBullet GUI (needs a display); false: headless DIRECT',
    'servo_time_constant': 'servo response time constant [s]',
    'servo_delay': 'latency from a position command to the servo setpoint [s], 0..1 (worm bag '
                   'calibrate fits it)',
    'servo_max_speed': 'servo speed limit [rad/s]; 0 for the rated speed of the robot '
                       'parameters',
    'shadow_time_constant': 'shadow: time constant with which the joints follow the '
                            'measurement [s]',
    'divergence_threshold': 'twin: WARN when the window RMS joint error exceeds this [rad]',
    'divergence_window': 'twin: divergence window [s]',
    'seed': 'seed of the range noise',
}
_SENSOR_DESCRIPTIONS = {
    'field_of_view': 'range: full cone angle [rad]',
    'ray_count': 'range: rays cast per reading',
    'min_range': 'range: minimum range [m]',
    'max_range': 'range: maximum range [m]',
    'rate': 'range: readings per second [Hz]',
    'mount_xyz': 'range: offset from range_link [m]',
    'mount_pitch': 'range: pitch down from range_link [rad]',
    'noise': 'range: Gaussian noise sigma [m]',
}
_NODE_DESCRIPTIONS = {
    'joint_names': 'joint names, head end first',
    'real_time': 'true: real-time pacing on the node clock; false: as fast as possible, '
                 'publishing /clock',
    'publish_rate': 'physics-advance and publish rate [Hz]',
    'diagnostics_rate': '/diagnostics rate [Hz]',
    'max_catch_up': 'real time: largest backlog run in one tick [s]; more is dropped and counted',
    'publish_tf': 'publish odom -> base_link on /tf',
}
#: The node's own settings that may change at run time.
_NODE_RUNTIME = ('publish_rate', 'diagnostics_rate', 'max_catch_up')
_NODE_NAMES = {f.name for f in fields(NodeSettings)}


def _table() -> tuple[ParameterSpec, ...]:
    core = specs_for(TwinConfig(), _CORE_DESCRIPTIONS, dynamic=('surface',),
                     read_only=set(_CORE_DESCRIPTIONS) - RUNTIME_FIELDS,
                     only=list(_CORE_DESCRIPTIONS))
    sensor = specs_for(RangeSensorConfig(), _SENSOR_DESCRIPTIONS,
                       read_only=set(_SENSOR_DESCRIPTIONS))
    node = specs_for(NodeSettings(), _NODE_DESCRIPTIONS,
                     read_only=set(_NODE_DESCRIPTIONS) - set(_NODE_RUNTIME))
    # The scene parameter is text (a path or YAML), not the Scene object it becomes.
    return (tuple(replace(p, default='') if p.name == 'scene' else p for p in core)
            + tuple(replace(p, name=f'sensor.{p.name}') for p in sensor) + node)


#: Every parameter of the node, in declaration order.
PARAMETERS: tuple[ParameterSpec, ...] = _table()
#: Names that may change at run time.
RUNTIME = frozenset(p.name for p in PARAMETERS if not p.read_only)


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
    _check_rates(settings, config)
    return settings, config, robot


def _check_rates(settings: NodeSettings, config: TwinConfig) -> None:
    if settings.publish_rate > config.physics_rate:
        raise SimConfigError(f'publish_rate {settings.publish_rate} Hz must not exceed '
                             f'physics_rate {config.physics_rate} Hz')


def rebuild(config: TwinConfig, values: Mapping[str, Any]) -> TwinConfig:
    """``config`` with the run-time parameters among ``values`` replaced (validated)."""
    changes = {k: v for k, v in values.items() if k in RUNTIME and k not in _NODE_NAMES}
    return replace(config, **changes)


def update(settings: NodeSettings, config: TwinConfig,
           changes: Mapping[str, Any]) -> tuple[NodeSettings, TwinConfig]:
    """
    The node ``settings`` and core ``config`` with the run-time parameters in ``changes``.

    Validated as at start-up; the other names in ``changes`` are ignored (the runtime refuses
    a read-only parameter before). SimConfigError says why an update is refused.
    """
    node = {k: v for k, v in changes.items() if k in RUNTIME and k in _NODE_NAMES}
    new_settings, new_config = replace(settings, **node), rebuild(config, changes)
    _check_rates(new_settings, new_config)
    return new_settings, new_config


def startup_line(config: TwinConfig, settings: NodeSettings, ground_mu: float) -> str:
    """The node's log line once it is up (tests and launch files wait for ``twin up``)."""
    pace = 'real time' if settings.real_time else 'as fast as possible, publishing /clock'
    return (f'twin up: mode {config.mode.value}, control {config.control.value}, surface '
            f'{config.surface} (ground mu {ground_mu:g}), {len(config.scene.obstacles)} '
            f'obstacle(s), physics {config.physics_rate:g} Hz x {config.solver_iterations} '
            f'iterations (residual {config.solver_residual_threshold:g}), publish '
            f'{settings.publish_rate:g} Hz, {pace}')


def output_topics(mode: TwinMode, settings: NodeSettings) -> dict[str, str]:
    """
    The node's outputs in ``mode`` and their relative topics, in :func:`twin_msgs.outputs`' names.

    Joint states and odometry move under ``twin/`` where the hardware publishes its own; /tf if
    ``publish_tf``, /clock as fast as possible, the divergence in mode twin.
    """
    topics = {'joints': 'joint_states' if mode is TwinMode.SIM else 'twin/joint_states',
              'odom': 'twin/odom' if mode is TwinMode.TWIN else 'odom', 'range': 'range'}
    if settings.publish_tf:
        topics['tf'] = '/tf'
    if not settings.real_time:
        topics['clock'] = '/clock'
    if mode is TwinMode.TWIN:
        topics['divergence'] = 'twin/divergence'
    return topics
