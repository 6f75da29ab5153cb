"""The comparison report: what was compared, as a dict (JSON) or Markdown."""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any

import numpy as np

from worm_analysis.compare import ControllerMetrics, Displacement, JointComparison
from worm_analysis.labels import HARDWARE, lag_sentence, ROLE, RUN, Stream
from worm_analysis.loop_health import TwinLoop


__all__ = ['DisplacementSource', 'Report', 'to_dict', 'to_markdown']


@dataclass(frozen=True)
class DisplacementSource:
    """Whose odometry a displacement is from (``hardware`` or ``twin``), in which bag and run."""

    whose: str
    bag: str
    #: The run's name with two bags, None with one.
    run: str | None = None

    @property
    def key(self) -> str:
        """``hardware``/``twin`` (one bag); ``<run>``/``<run> twin`` (two bags)."""
        if self.run is None:
            return self.whose
        return self.run if self.whose == HARDWARE else f'{self.run} twin'

    @property
    def title(self) -> str:
        """``hardware``, ``twin``, ``run day1`` or ``twin of run day1``."""
        if self.run is None:
            return self.whose
        return f'run {self.run}' if self.whose == HARDWARE else f'twin of run {self.run}'


@dataclass(frozen=True)
class Report:
    """Everything ``worm bag compare`` found; sections are absent when their topics are."""

    bags: tuple[str, ...]
    #: The reference stream (its samples are the time base) and the compared one.
    streams: tuple[Stream, Stream]
    joints: JointComparison | None = None
    #: Displacement per label (:attr:`DisplacementSource.key`).
    displacement: dict[str, Displacement] = field(default_factory=dict)
    #: Controller tracking: ``hardware`` with one bag, per run name with two.
    controllers: dict[str, list[ControllerMetrics]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    #: The twin's loop health, where the bag holds its /diagnostics: ``twin`` with one bag,
    #: per run name with two.
    twin: dict[str, TwinLoop] = field(default_factory=dict)
    #: Malformed samples left out: ``bag:topic[:law]`` -> reason -> count, and ``total``.
    skipped: dict[str, dict[str, int]] = field(default_factory=dict)
    #: Where each displacement is from (same keys as :attr:`displacement`).
    displacement_sources: dict[str, DisplacementSource] = field(default_factory=dict)
    #: '' or what a node said of a second system publishing its topics during the run.
    shared_domain: str = ''

    @property
    def two_runs(self) -> bool:
        """True when two bags (runs) are compared."""
        return self.streams[0].kind == RUN

    @property
    def error_convention(self) -> str:
        """The joint error's sign in words, e.g. ``twin - hardware``."""
        return f'{self.streams[1].name} - {self.streams[0].name}'

    @property
    def lag_text(self) -> str:
        """The lag in words, e.g. ``the hardware lags the twin by 8.6 ms``; '' without joints."""
        if self.joints is None:
            return ''
        text = lag_sentence(self.joints.lag.lag, *self.streams)
        return text if self.joints.lag.success else f'{text}; unreliable: {self.joints.lag.reason}'

    @property
    def problem(self) -> str:
        """'' if the comparison is valid, else why not (a shared domain, a twin behind time)."""
        if self.shared_domain:
            return (f'two systems shared the domain: {self.shared_domain}; the bag mixes their '
                    'messages')
        return self.twin_problem

    @property
    def twin_problem(self) -> str:
        """'' if every twin in the bags kept real time, else what went wrong (first bag first)."""
        for label, loop in self.twin.items():
            if not loop.valid:
                return f'run {label}: {loop.problem()}' if self.two_runs else loop.problem()
        return ''


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else round(float(x), 9)


def _per_joint(names: tuple[str, ...], **cols: np.ndarray) -> dict[str, dict[str, float | None]]:
    return {n: {k: _num(v[j]) for k, v in cols.items()} for j, n in enumerate(names)}


def _joints_dict(j: JointComparison, lag_text: str) -> dict[str, Any]:
    return {
        'time_source': j.time_source, 'samples': int(j.t.size),
        'overlap_s': _num(float(j.t[-1] - j.t[0])),
        'lag_s': _num(j.lag.lag), 'lag_text': lag_text,
        'lag_correlation': _num(j.lag.correlation),
        'lag_ok': j.lag.success, 'lag_reason': j.lag.reason,
        'rms_total_rad': _num(j.rms_total), 'max_total_rad': _num(j.max_total),
        'per_joint': _per_joint(j.names, rms_rad=j.rms, max_abs_rad=j.max_abs,
                                offset_rad=j.offset, rms_lag_corrected_rad=j.rms_lag_corrected),
    }


def _disp_dict(d: Displacement, source: DisplacementSource | None) -> dict[str, Any]:
    where = ({'odometry': source.whose, 'run': source.run, 'bag': source.bag} if source else {})
    return {
        **where, 'topic': d.topic, 'total_m': _num(d.total), 'cycles': int(d.per_cycle.size),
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


def _stream_dict(s: Stream) -> dict[str, Any]:
    return {'label': s.label, 'topic': s.topic, 'bag': s.bag}


def to_dict(report: Report) -> dict[str, Any]:
    """JSON-ready mapping (SI units: rad, m, s; ``null`` for undefined numbers)."""
    worst = next((v for v in report.twin.values() if not v.valid),
                 next(iter(report.twin.values()), None))
    ref, other = report.streams
    return {
        'valid': not report.problem, 'problem': report.problem,
        'twin': _twin_dict(worst) if worst is not None else None,
        'twin_by_run': {k: _twin_dict(v) for k, v in report.twin.items()},
        'bags': list(report.bags),
        'streams': {'reference': _stream_dict(ref), 'compared': _stream_dict(other)},
        'labels_from': ref.kind,
        'error_convention': report.error_convention,
        'lag_convention': (f'lag_s > 0: {ref.noun} lags {other.noun}, '
                           f'{ref.name}(t) = {other.name}(t - lag_s)'),
        'joints': _joints_dict(report.joints, report.lag_text) if report.joints else None,
        'displacement': {k: _disp_dict(v, report.displacement_sources.get(k))
                         for k, v in report.displacement.items()},
        'controllers': {k: [_ctrl_dict(c) for c in v] for k, v in report.controllers.items()},
        'skipped_samples': report.skipped,
        'notes': list(report.notes),
    }


def _deg(x: float) -> str:
    return f'{math.degrees(x):.3f}' if math.isfinite(x) else 'n/a'


def _md_joints(j: JointComparison, ref: Stream, other: Stream) -> list[str]:
    lag = f'{lag_sentence(j.lag.lag, ref, other)}; correlation {j.lag.correlation:.3f}'
    if not j.lag.success:
        lag += f' — unreliable: {j.lag.reason}'
    lines = [f'## Joints: {other.markdown} − {ref.markdown}', '',
             f'{j.t.size} samples over {j.t[-1] - j.t[0]:.2f} s ({j.time_source} stamps), at '
             f'the samples of {ref.noun}; error = {other.markdown} − {ref.markdown}.', '',
             f'Lag: {lag}.', '',
             '| joint | RMS [°] | max [°] | offset (lag removed) [°] | RMS lag-corrected [°] |',
             '|---|---|---|---|---|']
    for k, n in enumerate(j.names):
        lines.append(f'| {n} | {_deg(j.rms[k])} | {_deg(j.max_abs[k])} | {_deg(j.offset[k])} '
                     f'| {_deg(j.rms_lag_corrected[k])} |')
    lines.append(f'| all | {_deg(j.rms_total)} | {_deg(j.max_total)} | | |')
    return lines + ['']


def _md_disp(title: str, d: Displacement) -> list[str]:
    lines = [f'## Displacement: {title} (`{d.topic}`)', '',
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


def _md_ctrl(title: str, c: ControllerMetrics) -> list[str]:
    lines = [f'## Controller `{c.law}`: {title}', '',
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
    if report.shared_domain:
        lines += [f'**NOT VALID: {report.problem}. Give each system a ROS_DOMAIN_ID of its '
                  'own.**', '']
    elif report.twin_problem:
        lines += [f'**NOT VALID: {report.twin_problem}. This run does not compare the robot with '
                  'its twin; give the twin a core of its own or a lighter physics setting '
                  '(docs/bringup.md).**', '']
    ref, other = report.streams
    if report.two_runs:
        lines += [f'Runs: {ref.label} (`{ref.bag}`) and {other.label} (`{other.bag}`); joint '
                  f'states `{ref.topic}`' + ('' if ref.topic == other.topic
                                             else f' and `{other.topic}`') + '.', '']
    else:
        lines += [f'Bag: `{ref.bag}`. ' + ' against '.join(
            s.markdown if s.kind != ROLE else f'{s.label} (`{s.topic}`)'
            for s in report.streams) + '.', '']
    for label, loop in report.twin.items():
        whose = f'Twin of run {label}' if report.two_runs else 'Twin'
        lines += [f'{whose}: real-time factor {loop.real_time_factor_min:.3f} at worst, '
                  f'{loop.real_time_factor_mean:.3f} mean over {loop.windows} windows, '
                  f'{loop.dropped_s:.3f} s dropped.', '']
    if report.joints is not None:
        lines += _md_joints(report.joints, ref, other)
    for key, disp in report.displacement.items():
        source = report.displacement_sources.get(key)
        lines += _md_disp(source.title if source else key, disp)
    for label, ctrls in report.controllers.items():
        for c in ctrls:
            lines += _md_ctrl(f'run {label}' if report.two_runs else label, c)
    if report.notes:
        lines += ['## Notes', ''] + [f'- {n}' for n in report.notes] + ['']
    return '\n'.join(lines).rstrip() + '\n'
