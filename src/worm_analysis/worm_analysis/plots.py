"""
Figures of a comparison (matplotlib, Agg): the thesis' Figures 6.9–6.14 and Table 6.2 from a run.

Every figure has a title, and its legends name the streams as the report does (hardware and
twin, the topics, or the runs; worm_analysis.labels).

- ``joints.png``: both streams per joint against time; ``joint_errors.png``: e.g. twin −
  hardware, raw and with the lag taken out.
- ``controller_<law>.png`` (trajectory: desired and measured per joint, Figs. 6.9/6.11/6.13)
  and ``controller_<law>_error.png`` (error per joint, Figs. 6.10/6.12/6.14); with two bags
  ``controller_<law>_<run>[_error].png``.
- ``displacement.png``: head displacement against time with cycle boundaries, and per cycle
  desired η against actual (Table 6.2), for each odometry (hardware, twin) of each run.
"""

from __future__ import annotations

from pathlib import Path
import re
from typing import Any, TYPE_CHECKING

import matplotlib


matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from worm_analysis.compare import ControllerMetrics, Displacement, JointComparison
from worm_analysis.labels import lag_sentence, Stream
from worm_analysis.report import DisplacementSource, Report


if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


__all__ = ['write_plots']


def _joint_axes(n: int, title: str) -> tuple[Figure, list[Axes]]:
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 1.6 * n + 1.0), squeeze=False)
    fig.suptitle(title)
    return fig, list(axes[:, 0])


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _joint_figure(path: Path, title: str, names: tuple[str, ...] | list[str], t: np.ndarray,
                  curves: list[tuple[np.ndarray, dict[str, Any]]],
                  zero_line: bool = False) -> Path:
    """One row per joint: each curve (radians, one column per joint; plot style) in degrees."""
    fig, axes = _joint_axes(len(names), title)
    for k, (ax, name) in enumerate(zip(axes, names, strict=True)):
        for values, style in curves:
            ax.plot(t, np.degrees(values[:, k]), **style)
        if zero_line:
            ax.axhline(0, color='k', lw=0.5)
        ax.set_ylabel(f'{name} [°]')
        ax.grid(alpha=0.3)
    if any('label' in style for _, style in curves):
        axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('time [s]')
    return _save(fig, path)


def _plot_joints(j: JointComparison, ref: Stream, other: Stream, out: Path) -> list[Path]:
    t = j.t - j.t[0]
    shifted = np.full_like(j.b, np.nan)
    for k in range(j.b.shape[1]):
        ok = np.isfinite(j.b[:, k])
        if ok.sum() >= 2:
            shifted[:, k] = np.interp(j.t - j.lag.lag, j.t[ok], j.b[ok, k],
                                      left=np.nan, right=np.nan)
    return [
        _joint_figure(out / 'joints.png', f'Joint angles: {ref.name} and {other.name}', j.names,
                      t, [(j.a, {'label': _legend(ref), 'lw': 1.2}),
                          (j.b, {'label': _legend(other), 'lw': 1.0, 'ls': '--'})]),
        _joint_figure(out / 'joint_errors.png',
                      f'Joint error {other.name} − {ref.name}\n'
                      f'({lag_sentence(j.lag.lag, ref, other)})', j.names, t,
                      [(j.error, {'lw': 1.0, 'label': 'raw'}),
                       (shifted - j.a, {'lw': 1.0, 'label': 'lag removed'})], zero_line=True)]


def _legend(s: Stream) -> str:
    return s.name if s.name == s.topic else f'{s.name} ({s.topic})'


def _slug(text: str) -> str:
    """``text`` as part of a file name: runs of other characters than [A-Za-z0-9.-] as _."""
    return re.sub(r'[^A-Za-z0-9.-]+', '_', text).strip('_') or 'run'


def _plot_controller(title: str, run: str | None, c: ControllerMetrics,
                     out: Path) -> list[Path]:
    t = c.t - c.t[0]
    stem = f'controller_{c.law or "unnamed"}' + (f'_{_slug(run)}' if run is not None else '')
    return [
        _joint_figure(out / f'{stem}.png', f'{c.law.upper()} controller: trajectory ({title})',
                      c.names, t, [(c.desired, {'label': 'desired', 'lw': 1.2}),
                                   (c.measured, {'label': 'measured', 'lw': 1.0, 'ls': '--'})]),
        _joint_figure(out / f'{stem}_error.png',
                      f'{c.law.upper()} controller: error desired − measured ({title})',
                      c.names, t, [(c.error, {'lw': 1.0, 'color': 'tab:red'})],
                      zero_line=True)]


def _plot_displacement(disps: dict[str, Displacement],
                       sources: dict[str, DisplacementSource], out: Path) -> Path:
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6))
    titles = {k: (sources[k].title if k in sources else k) for k in disps}
    fig.suptitle('Head displacement: ' + ', '.join(titles.values()))
    width = 0.8 / (len(disps) + 1)
    for i, (key, d) in enumerate(disps.items()):
        label = titles[key]
        top.plot(d.t - d.t[0], d.forward * 100, label=f'{label} ({d.topic})')
        for tb in d.cycle_end:
            top.axvline(tb - d.t[0], color='grey', lw=0.5, ls=':')
        if d.per_cycle.size:
            x = np.arange(1, d.per_cycle.size + 1)
            if i == 0:
                bottom.bar(x - width * len(disps) / 2, d.desired * 100, width,
                           label='desired η', color='lightgrey')
            bottom.bar(x + width * (i + 1 - len(disps) / 2), d.per_cycle * 100, width,
                       label=f'actual ({label})')
    top.set_title('along the initial heading; dotted: gait cycle ends', fontsize=9)
    top.set_xlabel('time [s]')
    top.set_ylabel('head displacement [cm]')
    top.grid(alpha=0.3)
    top.legend(fontsize=8)
    bottom.set_title('per gait cycle: desired η and actual', fontsize=9)
    bottom.set_xlabel('gait cycle')
    bottom.xaxis.get_major_locator().set_params(integer=True)
    bottom.set_ylabel('displacement per cycle [cm]')
    bottom.grid(alpha=0.3, axis='y')
    if bottom.has_data():
        bottom.legend(fontsize=8)
    return _save(fig, out / 'displacement.png')


def write_plots(report: Report, folder: str | Path) -> list[Path]:
    """Write every figure the report has data for into ``folder``; returns their paths."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    if report.joints is not None:
        paths += _plot_joints(report.joints, *report.streams, out)
    for label, ctrls in report.controllers.items():
        run = label if report.two_runs else None
        for c in ctrls:
            paths += _plot_controller(f'run {label}' if run else label, run, c, out)
    if report.displacement:
        paths.append(_plot_displacement(report.displacement, report.displacement_sources, out))
    return paths
