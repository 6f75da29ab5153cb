"""The comparison report: what was compared, as a dict (JSON) or Markdown."""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any

import numpy as np

from worm_analysis.compare import ControllerMetrics, Displacement, JointComparison
from worm_analysis.loop_health import TwinLoop


__all__ = ['Report', 'to_dict', 'to_markdown']


@dataclass(frozen=True)
class Report:
    """Everything ``worm bag compare`` found; sections are absent when their topics are."""

    bags: tuple[str, ...]
    topic_a: str
    topic_b: str
    joints: JointComparison | None = None
    #: Displacement per bag (label -> result).
    displacement: dict[str, Displacement] = field(default_factory=dict)
    #: Controller tracking per bag label.
    controllers: dict[str, list[ControllerMetrics]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    #: The twin's loop health per bag label, where the bag holds its /diagnostics.
    twin: dict[str, TwinLoop] = field(default_factory=dict)
    #: Malformed samples left out: ``bag:topic[:law]`` -> reason -> count, and ``total``.
    skipped: dict[str, dict[str, int]] = field(default_factory=dict)

    @property
    def twin_problem(self) -> str:
        """'' if every twin in the bags kept real time, else what went wrong (first bag first)."""
        for label, loop in self.twin.items():
            if not loop.valid:
                return f'{label}: {loop.problem()}' if len(self.twin) > 1 else loop.problem()
        return ''


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else round(float(x), 9)


def _per_joint(names: tuple[str, ...], **cols: np.ndarray) -> dict[str, dict[str, float | None]]:
    return {n: {k: _num(v[j]) for k, v in cols.items()} for j, n in enumerate(names)}


def _joints_dict(j: JointComparison) -> dict[str, Any]:
    return {
        'time_source': j.time_source, 'samples': int(j.t.size),
        'overlap_s': _num(float(j.t[-1] - j.t[0])),
        'lag_s': _num(j.lag.lag), 'lag_correlation': _num(j.lag.correlation),
        'lag_ok': j.lag.success, 'lag_reason': j.lag.reason,
        'rms_total_rad': _num(j.rms_total), 'max_total_rad': _num(j.max_total),
        'per_joint': _per_joint(j.names, rms_rad=j.rms, max_abs_rad=j.max_abs,
                                offset_rad=j.offset, rms_lag_corrected_rad=j.rms_lag_corrected),
    }


def _disp_dict(d: Displacement) -> dict[str, Any]:
    return {
        'topic': d.topic, 'total_m': _num(d.total), 'cycles': int(d.per_cycle.size),
        'per_cycle_m': [_num(v) for v in d.per_cycle],
        'desired_m': [_num(v) for v in d.desired],
        'error_m': [_num(v) for v in d.error],
        'mean_per_cycle_m': _num(float(d.per_cycle.mean())) if d.per_cycle.size else None,
        'note': d.reason,
    }


def _ctrl_dict(c: ControllerMetrics) -> dict[str, Any]:
    return {'law': c.law, 'samples': int(c.t.size), 'rms_total_rad': _num(c.rms_total),
            'per_joint': _per_joint(c.names, rms_rad=c.rms, max_abs_rad=c.max_abs,
                                    iae_rad_s=c.iae, final_abs_rad=c.final_abs)}


def _twin_dict(loop: TwinLoop) -> dict[str, Any]:
    return {'valid': loop.valid, 'real_time': loop.real_time, 'windows': loop.windows,
            'real_time_factor_min': _num(loop.real_time_factor_min),
            'real_time_factor_mean': _num(loop.real_time_factor_mean),
            'dropped_s': _num(loop.dropped_s), 'tick_mean_ms': _num(loop.tick_mean_ms),
            'cpu_percent_mean': _num(loop.cpu_percent_mean)}


def to_dict(report: Report) -> dict[str, Any]:
    """JSON-ready mapping (SI units: rad, m, s; ``null`` for undefined numbers)."""
    worst = next((v for v in report.twin.values() if not v.valid),
                 next(iter(report.twin.values()), None))
    return {
        'valid': not report.twin_problem, 'problem': report.twin_problem,
        'twin': _twin_dict(worst) if worst is not None else None,
        'twin_by_bag': {k: _twin_dict(v) for k, v in report.twin.items()},
        'bags': list(report.bags), 'a': report.topic_a, 'b': report.topic_b,
        'error_convention': 'b - a', 'lag_convention': 'a(t) = b(t - lag); lag > 0: a later',
        'joints': _joints_dict(report.joints) if report.joints else None,
        'displacement': {k: _disp_dict(v) for k, v in report.displacement.items()},
        'controllers': {k: [_ctrl_dict(c) for c in v] for k, v in report.controllers.items()},
        'skipped_samples': report.skipped,
        'notes': list(report.notes),
    }


def _deg(x: float) -> str:
    return f'{math.degrees(x):.3f}' if math.isfinite(x) else 'n/a'


def _md_joints(j: JointComparison, a: str, b: str) -> list[str]:
    lag = f'{j.lag.lag * 1e3:.1f} ms (correlation {j.lag.correlation:.3f})'
    if not j.lag.success:
        lag += f' — unreliable: {j.lag.reason}'
    lines = [f'## Joints: `{b}` − `{a}`', '',
             f'{j.t.size} samples over {j.t[-1] - j.t[0]:.2f} s ({j.time_source} stamps); '
             f'lag of a behind b: {lag}.', '',
             '| joint | RMS [°] | max [°] | offset (lag removed) [°] | RMS lag-corrected [°] |',
             '|---|---|---|---|---|']
    for k, n in enumerate(j.names):
        lines.append(f'| {n} | {_deg(j.rms[k])} | {_deg(j.max_abs[k])} | {_deg(j.offset[k])} '
                     f'| {_deg(j.rms_lag_corrected[k])} |')
    lines.append(f'| all | {_deg(j.rms_total)} | {_deg(j.max_total)} | | |')
    return lines + ['']


def _md_disp(label: str, d: Displacement) -> list[str]:
    lines = [f'## Displacement: {label} (`{d.topic}`)', '',
             f'Total {d.total * 100:.2f} cm over {d.t[-1] - d.t[0]:.1f} s.'
             + (f' {d.reason}.' if d.reason else ''), '']
    if d.per_cycle.size:
        lines += ['| cycle | desired η [cm] | actual [cm] | e = actual − desired [cm] |',
                  '|---|---|---|---|']
        for k in range(d.per_cycle.size):
            lines.append(f'| {k + 1} | {d.desired[k] * 100:.2f} | {d.per_cycle[k] * 100:.2f} '
                         f'| {d.error[k] * 100:+.2f} |')
        lines.append(f'| mean | {d.desired.mean() * 100:.2f} | {d.per_cycle.mean() * 100:.2f} '
                     f'| {d.error.mean() * 100:+.2f} |')
        lines.append('')
    return lines


def _md_ctrl(label: str, c: ControllerMetrics) -> list[str]:
    lines = [f'## Controller `{c.law}`: {label}', '',
             f'{c.t.size} samples over {c.t[-1] - c.t[0]:.2f} s; RMS over all joints '
             f'{_deg(c.rms_total)}°.', '',
             '| joint | RMS [°] | max [°] | IAE [°·s] | final [°] |', '|---|---|---|---|---|']
    for k, n in enumerate(c.names):
        lines.append(f'| {n} | {_deg(c.rms[k])} | {_deg(c.max_abs[k])} | {_deg(c.iae[k])} '
                     f'| {_deg(c.final_abs[k])} |')
    return lines + ['']


def to_markdown(report: Report) -> str:
    """The report for a terminal or a lab notebook (degrees, centimetres)."""
    lines = ['# worm bag compare', '']
    if report.twin_problem:
        lines += [f'**NOT VALID: {report.twin_problem}. This run does not compare the robot with '
                  'its twin; give the twin a core of its own or a lighter physics setting '
                  '(docs/bringup.md).**', '']
    lines += ['Bags: ' + ', '.join(f'`{b}`' for b in report.bags), '']
    for label, loop in report.twin.items():
        lines += [f'Twin ({label}): real-time factor {loop.real_time_factor_min:.3f} at worst, '
                  f'{loop.real_time_factor_mean:.3f} mean over {loop.windows} windows, '
                  f'{loop.dropped_s:.3f} s dropped.', '']
    if report.joints is not None:
        lines += _md_joints(report.joints, report.topic_a, report.topic_b)
    for label, disp in report.displacement.items():
        lines += _md_disp(label, disp)
    for label, ctrls in report.controllers.items():
        for c in ctrls:
            lines += _md_ctrl(label, c)
    if report.notes:
        lines += ['## Notes', ''] + [f'- {n}' for n in report.notes] + ['']
    return '\n'.join(lines).rstrip() + '\n'
