"""
What ``worm bag calibrate`` writes: the twin node's params YAML and a Markdown report.

The YAML has the node key ``/**/twin`` and ``ros__parameters`` with the twin node's parameter
names (worm_sim/config/twin.yaml); only the fitted parameters are written, so the file can be
passed after the defaults (``--params-file twin.yaml --params-file params.yaml``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from worm_analysis.calibrate import CalibrationResult, Divergence


__all__ = ['params_yaml', 'to_markdown', 'twin_parameters', 'write_params']

UNITS = {'servo_time_constant': ('ms', 1e3), 'servo_delay': ('ms', 1e3),
         'servo_max_speed': ('rad/s', 1.0), 'surface': ('μ', 1.0)}


def twin_parameters(result: CalibrationResult) -> dict[str, Any]:
    """The fitted twin node parameters (``surface`` only when friction was fitted)."""
    p = result.params
    out: dict[str, Any] = {'servo_time_constant': round(p.servo_time_constant, 5),
                           'servo_delay': round(p.servo_delay, 5),
                           'servo_max_speed': round(p.servo_max_speed, 4)}
    if result.friction_fitted:
        out['surface'] = round(p.surface, 4)
    return out


def params_yaml(result: CalibrationResult) -> str:
    """The params file text: a comment with the fit's provenance, then ``/**/twin``."""
    before, after = result.rows[0][1], result.rows[1][1]
    d = result.data
    head = (f'# worm bag calibrate {d.path}: window {d.start - d.origin:.3f}..'
            f'{d.end - d.origin:.3f} s after the first command '
            f'({d.time_source} stamps), {result.options.replay.physics_rate:g} Hz fit\n'
            f'# RMS joint error {before.rms_total:.4f} -> {after.rms_total:.4f} rad '
            f'({result.rows[2][0]}: {result.rows[2][1].rms_total:.4f} -> '
            f'{result.rows[3][1].rms_total:.4f})\n')
    body = {'/**/twin': {'ros__parameters': twin_parameters(result)}}
    return head + yaml.safe_dump(body, sort_keys=False, allow_unicode=True)


def write_params(result: CalibrationResult, path: str | Path) -> Path:
    """Write :func:`params_yaml` to ``path``."""
    path = Path(path)
    path.write_text(params_yaml(result), encoding='utf-8')
    return path


def _value(name: str, value: float, digits: int = 4) -> str:
    unit, scale = UNITS[name]
    if name == 'servo_max_speed' and value == 0:
        return 'rated'
    return f'{value * scale:.{digits}g} {unit}' if unit != 'μ' else f'{value:.3f}'


def _row(label: str, d: Divergence) -> str:
    per = ' | '.join(f'{math.degrees(v):.3f}' for v in d.rms)
    fwd = '—' if d.forward_rms is None else f'{d.forward_rms * 100:.3f}'
    lag = f'{d.lag.lag * 1e3:+.1f}' + ('' if d.lag.success else '?')
    return (f'| {label} | {per} | {math.degrees(d.rms_total):.3f} | '
            f'{math.degrees(d.max_abs):.3f} | {lag} | {fwd} |')


def to_markdown(result: CalibrationResult) -> str:
    """Parameters (start, fitted, formal error, identified) and divergence before and after."""
    d = result.data
    lines = [f'# Calibration of {d.path}', '',
             f'Window {d.start - d.origin:.3f}..{d.end - d.origin:.3f} s after the first '
             f'command ({d.end - d.start:.2f} s, '
             f'{int(d.in_window.sum())} joint samples, {d.time_source} stamps); '
             f'{result.evaluations} replays in {result.runtime:.1f} s.', '',
             '| parameter | start | fitted | ± (formal) | bounds | identified |',
             '|---|---|---|---|---|---|']
    for f in result.fits:
        err = '—' if math.isnan(f.stderr) else _value(f.name, f.stderr, 2)
        lo, hi = (_value(f.name, b) for b in f.bounds)
        ident = 'yes' if f.identified else 'no'
        lines.append(f'| {f.name} | {_value(f.name, f.start)} | {_value(f.name, f.value)} | '
                     f'{err} | {lo}..{hi} | {ident}{": " + f.note if f.note else ""} |')
    if math.isfinite(result.correlation):
        lines += ['', f'Correlation of the τ and L estimates: {result.correlation:+.2f} (a lag '
                  'and a delay differ only in the shape of the response).']
    names = ' | '.join(d.names)
    lines += ['', 'RMS joint error twin − measured [deg]; lag of the measurement behind the twin '
              '[ms]; head displacement RMS error [cm]:', '',
              f'| run | {names} | all | max | lag | displacement |',
              '|---|' + '---|' * (len(d.names) + 4)]
    lines += [_row(label, dv) for label, dv in result.rows]
    if not result.success:
        lines += ['', f'The optimiser did not converge: {result.reason}']
    return '\n'.join(lines) + '\n'
