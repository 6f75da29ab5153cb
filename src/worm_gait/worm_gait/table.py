"""
Thesis Table 6.1 (desired step η, hump angle θ, displacement measured in Isaac Sim) reproduced.

θ ours is arccos(1 − η / 2l) with l = robot.pitch; ``reachable`` says whether the robot can run
that gait (the 20 cm row needs θ = 108°, beyond the ±90° joint limits).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import math
from typing import Any

from worm_description.robot import default_robot, RobotParameters
from worm_gait.ik import hump_angle, solve_step


__all__ = ['TABLE_6_1', 'TableRow', 'reproduce_table']

#: (η desired [cm], θ [deg], η actual in Isaac Sim [cm], error [cm]) as printed.
TABLE_6_1: tuple[tuple[float, float, float, float], ...] = (
    (0.2, 9.29, 0.219, 0.019),
    (0.8, 18.66, 0.786, -0.014),
    (1.0, 20.87, 1.008, 0.008),
    (2.0, 29.68, 1.977, -0.023),
    (3.0, 36.57, 3.087, 0.087),
    (4.0, 42.48, 4.000, 0.000),
    (5.0, 47.78, 5.005, 0.005),
    (10.0, 69.89, 10.142, 0.142),
    (12.0, 77.73, 11.989, -0.011),
    (15.0, 89.11, 15.016, 0.016),
    (20.0, 108.22, 20.314, 0.314),
)


@dataclass(frozen=True)
class TableRow:
    """One row: η [m], θ ours and the thesis' θ [deg], their difference, and reachability."""

    step_length: float
    theta_ours_deg: float
    theta_thesis_deg: float
    difference_deg: float
    eta_actual_thesis: float
    reachable: bool
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """Plain dict for JSON."""
        return asdict(self)


def reproduce_table(robot: RobotParameters | None = None) -> tuple[TableRow, ...]:
    """Every row of Table 6.1 with θ computed from η and ``robot.pitch``."""
    robot = robot or default_robot()
    rows = []
    for eta_cm, theta_deg, actual_cm, _ in TABLE_6_1:
        eta = eta_cm / 100.0
        ours = math.degrees(hump_angle(eta, robot.pitch))
        ik = solve_step(eta, robot)
        rows.append(TableRow(eta, ours, theta_deg, ours - theta_deg, actual_cm / 100.0,
                             ik.success, ik.reason))
    return tuple(rows)
