"""
The twin node's parameters: one table over :class:`~worm_sim.config.TwinConfig`.

Pure (no ROS imports). Defaults come from the config dataclasses, so this module restates no
number. ``surface`` is a Table 6.2 preset name or a μ (a number, or a string holding one);
``scene`` is a YAML file path or inline YAML; ``sensor.<field>`` are the range sensor's fields.
Read-only parameters shape the world or the node's outputs (changing them would rebuild them and
reset the robot); the others (:data:`~worm_sim.config.RUNTIME_FIELDS`) may change at run time:
:func:`reconfigure` validates a change as :func:`config_from` does at start-up.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from worm_common.parameters import ParameterSpec, specs_for
from worm_sim.config import RUNTIME_FIELDS, TwinConfig
from worm_sim.errors import SimConfigError
from worm_sim.sensor import RangeSensorConfig


__all__ = ['PARAMETERS', 'RUNTIME', 'config_from', 'reconfigure', 'startup_line']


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


def _table() -> tuple[ParameterSpec, ...]:
    defaults = TwinConfig()
    core = specs_for(defaults, _CORE_DESCRIPTIONS, dynamic=('surface',),
                     read_only=set(_CORE_DESCRIPTIONS) - RUNTIME_FIELDS,
                     only=list(_CORE_DESCRIPTIONS))
    sensor = specs_for(RangeSensorConfig(), _SENSOR_DESCRIPTIONS,
                       read_only=set(_SENSOR_DESCRIPTIONS))
    node = specs_for(defaults, _NODE_DESCRIPTIONS,
                     read_only=set(_NODE_DESCRIPTIONS) - RUNTIME_FIELDS,
                     only=list(_NODE_DESCRIPTIONS))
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


def config_from(values: Mapping[str, Any]) -> TwinConfig:
    """A validated config from flat parameter ``values``; SimConfigError names the bad value."""
    flat = dict(values)
    if 'surface' in flat:
        flat['surface'] = _surface(flat['surface'])
    if 'scene' in flat:
        flat['scene'] = _scene(flat['scene'])
    if 'sensor.mount_xyz' in flat:
        flat['sensor.mount_xyz'] = tuple(float(v) for v in flat['sensor.mount_xyz'])
    try:
        return TwinConfig.from_mapping(flat)
    except TypeError as err:
        raise SimConfigError(str(err)) from err


def reconfigure(config: TwinConfig, changes: Mapping[str, Any]) -> TwinConfig:
    """
    ``config`` with the run-time ``changes``, validated as at start-up (pure).

    SimConfigError if one is read-only (it shapes the world or the outputs) or invalid, e.g. a
    ``publish_rate`` above the ``physics_rate``.
    """
    fixed = sorted(set(changes) - RUNTIME)
    if fixed:
        raise SimConfigError(f'parameter(s) {", ".join(fixed)} are read-only at run time')
    try:
        return replace(config, **changes)
    except TypeError as err:
        raise SimConfigError(f'bad twin parameter: {err}') from err


def startup_line(config: TwinConfig, ground_mu: float) -> str:
    """The node's log line once it is up (tests and launch files wait for ``twin up``)."""
    pace = 'real time' if config.real_time else 'as fast as possible, publishing /clock'
    return (f'twin up: mode {config.mode.value}, control {config.control.value}, surface '
            f'{config.surface} (ground mu {ground_mu:g}), {len(config.scene.obstacles)} '
            f'obstacle(s), physics {config.physics_rate:g} Hz x {config.solver_iterations} '
            f'iterations (residual {config.solver_residual_threshold:g}), publish '
            f'{config.publish_rate:g} Hz, {pace}')
