"""Figures of the comparison: joint angles and velocities of every law against time (6.7, 6.8)."""

from __future__ import annotations

from pathlib import Path

import matplotlib


matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from worm_control.simulate import Trajectory


__all__ = ['plot_runs']

_QUANTITY = {'q': ('angle [deg]', 'Joint angles'), 'qd': ('velocity [deg/s]', 'Joint velocities')}


def plot_runs(runs: tuple[Trajectory, ...], quantity: str, path: str | Path, title: str,
              names: tuple[str, ...] | None = None) -> Path:
    """One panel per joint, one line per law; the target dashed on angle plots. Returns path."""
    if quantity not in _QUANTITY:
        raise ValueError(f'quantity {quantity!r} must be q or qd')
    label, what = _QUANTITY[quantity]
    n = runs[0].target.size
    names = names or tuple(f'joint_{j + 1}' for j in range(n))
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 1.9 * n), constrained_layout=True)
    for j, ax in enumerate(np.atleast_1d(axes)):
        for run in runs:
            values = getattr(run, quantity)[:, j]
            ax.plot(run.t, np.degrees(values), lw=1.2,
                    label=run.law + (' (diverged)' if run.diverged else ''))
        if quantity == 'q':
            ax.axhline(np.degrees(runs[0].target[j]), color='k', ls='--', lw=0.8, label='θd')
        ax.set_ylabel(f'{names[j]}\n{label}', fontsize=8)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(ncol=5, fontsize=8, loc='upper right')
    np.atleast_1d(axes)[-1].set_xlabel('time [s]')
    fig.suptitle(f'{what}: {title}')
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
