"""
Register values with their units, for people (``worm bus read``); the JSON stays raw.

Positions in servo units and degrees (and the joint angle in radians when the ID drives a joint
of the mapping), voltages in mV and V, temperatures in °C, move times in ms, flags by name.
"""

from __future__ import annotations

from worm_driver.mapping import JointMap
from worm_driver.protocol import (
    FaultFlag,
    millivolts_to_volts,
    offset_to_degrees,
    ServoMode,
    units_to_degrees,
)


__all__ = ['describe']


def _position(units: int, joint: JointMap | None) -> str:
    text = f'{units} units = {units_to_degrees(units):.2f}°'
    if joint is not None:
        text += f' ({joint.name} {joint.to_radians(units):+.3f} rad)'
    return text


def _faults(mask: int) -> str:
    names = [f.name.lower().replace('_', '-') for f in FaultFlag
             if f and f in FaultFlag(mask) and f.name]
    return f'{mask} ({", ".join(names) or "none"})'


def describe(key: str, value: object, joint: JointMap | None = None) -> str:
    """One register's value with its units (``repr``-like for a key this does not know)."""
    if value is None:
        return '-'
    if key == 'position' and isinstance(value, int):
        return _position(value, joint)
    if key in ('move', 'preset') and isinstance(value, tuple):
        units, ms = value
        return f'{_position(units, joint)} in {ms} ms'
    if key == 'offset' and isinstance(value, int):
        return f'{value} units = {offset_to_degrees(value):+.2f}°'
    if key == 'angle_limits' and isinstance(value, tuple):
        lo, hi = value
        return f'{lo}..{hi} units = {units_to_degrees(lo):.2f}..{units_to_degrees(hi):.2f}°'
    if key == 'voltage' and isinstance(value, int):
        return f'{value} mV = {millivolts_to_volts(value):.2f} V'
    if key == 'voltage_limits' and isinstance(value, tuple):
        lo, hi = value
        return (f'{lo}..{hi} mV = {millivolts_to_volts(lo):.2f}..'
                f'{millivolts_to_volts(hi):.2f} V')
    if key in ('temperature', 'temperature_limit') and isinstance(value, int):
        return f'{value} °C'
    if key == 'mode' and isinstance(value, int):
        name = ServoMode(value).name.lower() if value in set(ServoMode) else 'unknown'
        return f'{value} ({name})'
    if key == 'motor_speed' and isinstance(value, int):
        return f'{value} (of ±1000)'
    if key == 'fault_mask' and isinstance(value, int):
        return _faults(value)
    return str(value)
