"""
Figures of one gait cycle, drawn with matplotlib's Agg canvas (no display needed).

Joint angles over time (thesis Figure 6.4) and the chain's shape at each key pose
(Figures 3.1–3.3).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from worm_description.robot import default_robot, RobotParameters
from worm_gait.cycle import CyclePlan
from worm_gait.errors import GaitParameterError
from worm_gait.gaits import Direction, displacement_per_cycle
from worm_gait.kinematics import body_length, fk_closed_form


__all__ = ['head_positions', 'plot_cycle']


def head_positions(plan: CyclePlan) -> list[float]:
    """
    Head x [m] at each key pose in the ground frame, if the anchoring of §6 holds.

    Head-forward: home → A anchors the head and pulls the tail in by η; the hump shifts keep the
    length; the last hump → home anchors the tail and pushes the head out by η. Tail-forward is
    the mirror image: the tail anchors first (the head comes back by η), then the head.
    """
    shift = displacement_per_cycle(plan.step_length, plan.direction)
    middle = 0.0 if plan.direction is Direction.HEAD_FORWARD else shift
    return [0.0, *(middle for _ in plan.poses[1:-1]), shift]


def _draw_angles(ax, plan: CyclePlan, rate: float) -> None:  # type: ignore[no-untyped-def]
    assert plan.trajectory is not None
    samples = plan.trajectory.sample_at_rate(rate)
    styles = ('-', '--', '-.', ':', (0, (6, 2, 1, 2)))
    for j in range(samples.q.shape[1]):   # joints 2/5 and 3/4 coincide in places: vary style
        ax.plot(samples.t, np.degrees(samples.q[:, j]), ls=styles[j % len(styles)],
                lw=2.2 - 0.25 * (j % len(styles)), label=f'joint {j + 1}')
    for edge, pose in zip(plan.trajectory.boundaries, plan.poses, strict=True):
        ax.axvline(edge, color='0.7', lw=0.8, ls='--')
        ax.annotate(pose.name, (edge, 1.0), xycoords=('data', 'axes fraction'),
                    ha='center', va='bottom', fontsize=9)
    ax.set_xlabel('time [s]')
    ax.set_ylabel('joint angle [deg]')
    ax.set_title(f'joint angles, η = {plan.step_length * 100:g} cm, '
                 f'θ = {math.degrees(plan.hump_angle):.2f}°', pad=16)
    ax.grid(True, alpha=0.3)
    ax.legend(loc='center left', bbox_to_anchor=(1.0, 0.5), fontsize=8)


def _draw_shapes(ax, plan: CyclePlan, pitch: float) -> None:  # type: ignore[no-untyped-def]
    gap = 1.6 * pitch
    heads = head_positions(plan)
    for row, (pose, head) in enumerate(zip(plan.poses, heads, strict=True)):
        pts = fk_closed_form(pose.angles, pitch)
        x, z = pts[:, 0] * 100 + head * 100, pts[:, 2] * 100 - row * gap * 100
        ax.plot(x, z, '-o', ms=3, lw=2)
        ax.axhline(-row * gap * 100, color='0.85', lw=0.8, zorder=0)
        ax.annotate(f'{pose.name}  L = {body_length(pts) * 100:.2f} cm', (x[0] + 1, z[0] + 0.4),
                    fontsize=8)
    ax.axvline(heads[-1] * 100, color='tab:red', lw=0.8, ls=':')
    ax.axvline(0.0, color='0.5', lw=0.8, ls=':')
    ax.set_aspect('equal')
    ax.set_xlabel('x [cm] (head → +x)')
    ax.set_yticks([])
    ends = ('head', 'tail')
    first, then = ends if plan.direction is Direction.HEAD_FORWARD else ends[::-1]
    ax.set_title(f'chain at each key pose (x:z 1:1, rows offset; the {first} anchors, '
                 f'then the {then})')


def plot_cycle(plan: CyclePlan, out: str | Path, robot: RobotParameters | None = None,
               rate: float = 200.0) -> Path:
    """Draw ``plan``'s joint angles and key-pose shapes to the PNG ``out``; return its path."""
    from matplotlib.figure import Figure

    if not plan.success or plan.trajectory is None:
        raise GaitParameterError(f'cannot plot a refused plan: {plan.reason}')
    robot = robot or default_robot()
    fig = Figure(figsize=(9.0, 8.5), layout='constrained')
    top, bottom = fig.subplots(2, 1, height_ratios=(1.0, 1.3))
    _draw_angles(top, plan, rate)
    _draw_shapes(bottom, plan, robot.pitch)
    path = Path(out)
    fig.savefig(path, dpi=110)
    return path
