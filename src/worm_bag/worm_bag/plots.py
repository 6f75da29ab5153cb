"""
Figures of a comparison (matplotlib, Agg): the thesis' Figures 6.9–6.14 and Table 6.2 from a run.

- ``joints.png``: a and b per joint against time; ``joint_errors.png``: b − a, raw and with the
  lag taken out.
- ``controller_<law>.png`` (trajectory: desired and measured per joint, Figs. 6.9/6.11/6.13)
  and ``controller_<law>_error.png`` (error per joint, Figs. 6.10/6.12/6.14).
- ``displacement.png``: head displacement against time with cycle boundaries, and per cycle
  desired η against actual (Table 6.2).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib


matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from worm_bag.compare import ControllerMetrics, Displacement, JointComparison
from worm_bag.report import Report


__all__ = ['write_plots']


def _joint_axes(n: int, title: str) -> tuple[plt.Figure, list[plt.Axes]]:
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 1.6 * n + 1.0), squeeze=False)
    fig.suptitle(title)
    return fig, list(axes[:, 0])


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot_joints(j: JointComparison, a: str, b: str, out: Path) -> list[Path]:
    t = j.t - j.t[0]
    fig, axes = _joint_axes(len(j.names), f'{a} (a) and {b} (b)')
    for k, (ax, name) in enumerate(zip(axes, j.names, strict=True)):
        ax.plot(t, np.degrees(j.a[:, k]), label='a', lw=1.2)
        ax.plot(t, np.degrees(j.b[:, k]), label='b', lw=1.0, ls='--')
        ax.set_ylabel(f'{name} [°]')
        ax.grid(alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('time [s]')
    paths = [_save(fig, out / 'joints.png')]
    shifted = np.full_like(j.b, np.nan)
    for k in range(j.b.shape[1]):
        ok = np.isfinite(j.b[:, k])
        if ok.sum() >= 2:
            shifted[:, k] = np.interp(j.t - j.lag.lag, j.t[ok], j.b[ok, k],
                                      left=np.nan, right=np.nan)
    fig, axes = _joint_axes(len(j.names), f'error b − a (lag {j.lag.lag * 1e3:.1f} ms)')
    for k, (ax, name) in enumerate(zip(axes, j.names, strict=True)):
        ax.plot(t, np.degrees(j.error[:, k]), lw=1.0, label='raw')
        ax.plot(t, np.degrees(shifted[:, k] - j.a[:, k]), lw=1.0, label='lag removed')
        ax.axhline(0, color='k', lw=0.5)
        ax.set_ylabel(f'{name} [°]')
        ax.grid(alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('time [s]')
    return paths + [_save(fig, out / 'joint_errors.png')]


def _plot_controller(label: str, c: ControllerMetrics, out: Path) -> list[Path]:
    t = c.t - c.t[0]
    stem = f'controller_{c.law or "unnamed"}' + (f'_{label}' if label != 'a' else '')
    fig, axes = _joint_axes(len(c.names), f'{c.law.upper()} controller: trajectory ({label})')
    for k, (ax, name) in enumerate(zip(axes, c.names, strict=True)):
        ax.plot(t, np.degrees(c.desired[:, k]), label='desired', lw=1.2)
        ax.plot(t, np.degrees(c.measured[:, k]), label='measured', lw=1.0, ls='--')
        ax.set_ylabel(f'{name} [°]')
        ax.grid(alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('time [s]')
    paths = [_save(fig, out / f'{stem}.png')]
    fig, axes = _joint_axes(len(c.names), f'{c.law.upper()} controller: error ({label})')
    for k, (ax, name) in enumerate(zip(axes, c.names, strict=True)):
        ax.plot(t, np.degrees(c.error[:, k]), lw=1.0, color='tab:red')
        ax.axhline(0, color='k', lw=0.5)
        ax.set_ylabel(f'{name} [°]')
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel('time [s]')
    return paths + [_save(fig, out / f'{stem}_error.png')]


def _plot_displacement(disps: dict[str, Displacement], out: Path) -> Path:
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6))
    width = 0.8 / (len(disps) + 1)
    for i, (label, d) in enumerate(disps.items()):
        top.plot(d.t - d.t[0], d.forward * 100, label=f'{label}: {d.topic}')
        for tb in d.cycle_end:
            top.axvline(tb - d.t[0], color='grey', lw=0.5, ls=':')
        if d.per_cycle.size:
            x = np.arange(1, d.per_cycle.size + 1)
            if i == 0:
                bottom.bar(x - width * len(disps) / 2, d.desired * 100, width,
                           label='desired η', color='lightgrey')
            bottom.bar(x + width * (i + 1 - len(disps) / 2), d.per_cycle * 100, width,
                       label=f'actual ({label})')
    top.set_xlabel('time [s]')
    top.set_ylabel('head displacement [cm]')
    top.grid(alpha=0.3)
    top.legend(fontsize=8)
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
        paths += _plot_joints(report.joints, report.topic_a, report.topic_b, out)
    for label, ctrls in report.controllers.items():
        for c in ctrls:
            paths += _plot_controller(label, c, out)
    if report.displacement:
        paths.append(_plot_displacement(report.displacement, out))
    return paths
