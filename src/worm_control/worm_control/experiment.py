"""
The thesis' controller comparison (§6, MATLAB study; Figures 6.7, 6.8) and its servo-mode twin.

Torque table: the fixed-base 5-link chain with the robot's masses and lengths, viscous joint
damping, Coriolis terms off unless asked, a step from q = 0 to θ_d = [0, 45, −45, −45, 45]° with
the thesis' gains. Servo table: the same laws as position-target controllers (θ_d + u) with the
hardware gains of §6 on servo lag models. Both are deterministic: no randomness is involved.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any

import numpy as np

from worm_control.dynamics import ChainParameters, JointModel
from worm_control.errors import ConfigError
from worm_control.laws import FPID, Law, PD, PID, SMC
from worm_control.metrics import run_metrics, RunMetrics
from worm_control.servo_model import ServoModel, ServoModelParameters
from worm_control.simulate import simulate_servo, simulate_torque, Trajectory
from worm_description.robot import default_robot, RobotParameters


__all__ = ['HARDWARE_GAINS', 'LAWS', 'THESIS_GAINS', 'CompareConfig', 'CompareResult',
           'format_table', 'make_law', 'run_compare']

LAWS = ('pd', 'pid', 'fpid', 'smc')
#: §6 MATLAB study (thesis line ~1132); ε of the text is the boundary layer ξ of eq. 5.34.
THESIS_GAINS: dict[str, dict[str, float]] = {
    'pd': {'kp': 12.0, 'kd': 4.0},
    'pid': {'kp': 0.4, 'kd': 0.002, 'ki': 0.05},
    'fpid': {'kp': 1.7, 'kd': 0.002, 'ki': 0.05, 'lam': 0.9, 'mu': 0.2},
    'smc': {'beta': 5.0, 'ks': 0.1, 'boundary': 0.01},
}
#: §6 hardware gains (Figures 5.1–5.3); the thesis gives none for SMC on hardware, so the servo
#: table reuses the MATLAB SMC figures, read as a position correction [rad].
HARDWARE_GAINS: dict[str, dict[str, float]] = {
    'pd': {'kp': 0.7, 'kd': 0.009},
    'pid': {'kp': 0.7, 'kd': 0.009, 'ki': 1.0},
    'fpid': {'kp': 0.7, 'kd': 0.009, 'ki': 1.0, 'lam': 0.8, 'mu': 0.4},
    'smc': {'beta': 5.0, 'ks': 0.1, 'boundary': 0.01},
}


def make_law(name: str, n: int, gains: dict[str, float], model: JointModel | None = None,
             memory: int = 1000) -> Law:
    """Build law ``name`` from a gain dict (keys as in THESIS_GAINS)."""
    g = gains
    if name == 'pd':
        return PD(n, g['kp'], g['kd'])
    if name == 'pid':
        return PID(n, g['kp'], g['ki'], g['kd'])
    if name == 'fpid':
        return FPID(n, g['kp'], g['ki'], g['kd'], g['lam'], g['mu'], memory=memory)
    if name == 'smc':
        return SMC(n, g['beta'], g['ks'], g['boundary'], model=model)
    raise ConfigError(f'unknown law {name!r}; laws: {", ".join(LAWS)}')


@dataclass(frozen=True)
class CompareConfig:
    """Horizon, steps and model switches of the comparison (defaults: the thesis' study)."""

    target_deg: tuple[float, ...] = (0.0, 45.0, -45.0, -45.0, 45.0)
    duration: float = 10.0
    dt: float = 1e-3
    damping: float = 0.5
    coriolis: bool = False
    gravity: bool = True
    hold: str = 'continuous'
    memory_s: float = 1.0
    servo_duration: float = 3.0
    servo_dt: float = 0.02
    servo_lag: float = 0.05
    laws: tuple[str, ...] = LAWS
    robot: RobotParameters = field(default_factory=default_robot)

    def __post_init__(self) -> None:
        for name in ('duration', 'dt', 'memory_s', 'servo_duration', 'servo_dt', 'servo_lag'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f'{name} {v} must be finite and > 0')
        if len(self.target_deg) != self.robot.n_joints:
            raise ConfigError(f'target has {len(self.target_deg)} angles for '
                              f'{self.robot.n_joints} joints')
        unknown = [k for k in self.laws if k not in LAWS]
        if unknown:
            raise ConfigError(f'unknown law(s) {unknown}; laws: {", ".join(LAWS)}')


@dataclass(frozen=True)
class CompareResult:
    """Runs and figures of both tables."""

    config: CompareConfig
    torque_runs: tuple[Trajectory, ...]
    torque_metrics: tuple[RunMetrics, ...]
    servo_runs: tuple[Trajectory, ...]
    servo_metrics: tuple[RunMetrics, ...]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary: settings, gains and both tables."""
        c = self.config
        return {
            'target_deg': list(c.target_deg), 'duration_s': c.duration, 'dt_s': c.dt,
            'damping': c.damping, 'coriolis': c.coriolis, 'gravity': c.gravity,
            'hold': c.hold, 'stall_torque': c.robot.servo.stall_torque,
            'torque': [{'gains': THESIS_GAINS[m.law], **m.as_dict()}
                       for m in self.torque_metrics],
            'servo': {'dt_s': c.servo_dt, 'lag_s': c.servo_lag,
                      'max_speed': c.robot.servo.max_speed,
                      'runs': [{'gains': HARDWARE_GAINS[m.law], **m.as_dict()}
                               for m in self.servo_metrics]},
        }


def run_compare(config: CompareConfig | None = None) -> CompareResult:
    """Run every law of ``config`` in torque mode and in servo mode."""
    c = config or CompareConfig()
    robot = c.robot
    target = np.radians(np.asarray(c.target_deg, float))
    model = JointModel(ChainParameters.from_robot(robot), c.damping, c.coriolis, c.gravity)
    n = model.n
    torque = tuple(
        simulate_torque(make_law(k, n, THESIS_GAINS[k], model, round(c.memory_s / c.dt)),
                        model, target, c.duration, c.dt, hold=c.hold) for k in c.laws)
    limits = np.asarray(robot.limits(), float)
    servo_params = ServoModelParameters.from_robot(robot, c.servo_lag)
    servo = tuple(
        simulate_servo(make_law(k, n, HARDWARE_GAINS[k], None,
                                max(2, round(c.memory_s / c.servo_dt))),
                       ServoModel(servo_params, np.zeros(n)), target, c.servo_duration,
                       c.servo_dt, limits) for k in c.laws)
    return CompareResult(c, torque, tuple(run_metrics(r) for r in torque),
                         servo, tuple(run_metrics(r) for r in servo))


def _cell(v: float | None, scale: float = 1.0, fmt: str = '{:.3f}') -> str:
    return 'not reached' if v is None else fmt.format(v * scale)


def format_table(rows: tuple[RunMetrics, ...], title: str, unit: str) -> str:
    """A plain-text table of ``rows``, with a line for every run that did not settle."""
    head = (f'{"law":6} {"rise [s]":>12} {"settle 2% [s]":>14} {"overshoot [%]":>14} '
            f'{"ss error [deg]":>15} {"IAE [rad s]":>12} {"peak |u| " + unit:>16}')
    lines = [title, head, '-' * len(head)]
    notes = []
    for m in rows:
        lines.append(f'{m.law:6} {_cell(m.rise_time):>12} {_cell(m.settling_time):>14} '
                     f'{_cell(m.overshoot, fmt="{:.1f}"):>14} '
                     f'{math.degrees(m.steady_state_error):>15.3f} {m.iae:>12.3f} '
                     f'{m.peak_u:>16.3f}')
        if m.diverged:
            notes.append(f'  {m.law}: DIVERGED with these gains.')
        elif not m.settled:
            notes.append(f'  {m.law}: does not settle within 2 % by the end of the run '
                         f'(final error {math.degrees(m.steady_state_error):.2f} deg); '
                         "gains are the thesis', not retuned.")
    return '\n'.join(lines + notes)
