"""
What ``worm bag calibrate`` takes from a bag: stamped commands, joint states, body odometry.

Commands (``/worm/joint_commands``, positions) and measured joint states (``/worm/joint_states``)
are put in the robot's joint order on one clock (header stamps when both topics have them,
else both receive times). The fitting window starts shortly before the commands first move
and lasts ``duration`` seconds (or to the end of the data).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from worm_analysis.errors import JointMismatchError, NotEnoughDataError
from worm_bag.errors import MessageTypeError
from worm_bag.reader import (
    _by_name,
    BagData,
    joint_series,
    JointSeries,
    odom_series,
    ODOMETRY,
    read_bag,
)
from worm_description.robot import default_robot


__all__ = ['CalibrationData', 'WindowOptions', 'load_calibration_data']

#: A command differing from the first by more than this [rad] starts the motion.
MOTION_THRESHOLD = 1e-3
#: Fewest joint-state samples inside the window that a fit accepts.
MIN_SAMPLES = 20


@dataclass(frozen=True)
class WindowOptions:
    """Topics and the window [s]; ``start`` counts from the first command (None: the motion)."""

    commands: str = '/worm/joint_commands'
    states: str = '/worm/joint_states'
    #: Body odometry of the robot itself (an external tracker); '' for none.
    odom: str = '/worm/odom'
    start: float | None = None
    duration: float = 4.0
    #: With ``start`` None, the window opens this long before the commands first move.
    lead: float = 0.2

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise NotEnoughDataError(f'window duration {self.duration} s must be > 0')


@dataclass(frozen=True)
class CalibrationData:
    """Commands and measurements in the robot's joint order; times in bag seconds."""

    path: str
    names: tuple[str, ...]
    #: Stamp of the first command [s]: the report's time origin.
    origin: float
    command_t: np.ndarray
    commands: np.ndarray
    state_t: np.ndarray
    states: np.ndarray
    start: float
    end: float
    time_source: str
    #: Forward displacement of base_link along its initial heading [m], or None.
    odom_t: np.ndarray | None = None
    odom_forward: np.ndarray | None = None

    @property
    def in_window(self) -> np.ndarray:
        """Mask of the joint-state samples inside the window."""
        return (self.state_t >= self.start) & (self.state_t <= self.end)


def _ordered(series: JointSeries, names: tuple[str, ...]) -> np.ndarray:
    if set(series.names) != set(names):
        raise JointMismatchError(
            f'{series.topic} names joints {list(series.names)}; the robot has {list(names)}')
    return series.position[:, [series.names.index(n) for n in names]]


def _receive_times(bag: BagData, series: JointSeries) -> JointSeries:
    msgs = bag.messages[series.topic]
    t = np.array([s * 1e-9 for s, _ in msgs])
    pos = np.vstack([_by_name(series.names, list(m.name), m.position) for _, m in msgs])
    order = np.argsort(t, kind='stable')
    return JointSeries(series.topic, t[order], series.names, pos[order], 'receive')


def _motion_start(t: np.ndarray, q: np.ndarray, topic: str) -> float:
    moved = np.nonzero(np.max(np.abs(q - q[0]), axis=1) > MOTION_THRESHOLD)[0]
    if moved.size == 0:
        raise NotEnoughDataError(
            f'{topic}: the commands never move (all within {MOTION_THRESHOLD} rad of the '
            'first): nothing to fit')
    return float(t[max(moved[0] - 1, 0)])


def _forward(bag: BagData, topic: str, start: float) -> tuple[np.ndarray, np.ndarray] | None:
    if not topic or not bag.has(topic, ODOMETRY):
        return None
    odom = odom_series(bag, topic)
    if odom.t.size < 2:
        return None
    psi = float(np.interp(start, odom.t, np.unwrap(odom.yaw)))
    fwd = odom.x * math.cos(psi) + odom.y * math.sin(psi)
    return odom.t, fwd - float(np.interp(start, odom.t, fwd))


def load_calibration_data(path: str, options: WindowOptions = WindowOptions()
                          ) -> CalibrationData:
    """Read and check the bag; NotEnoughDataError when the window holds too little."""
    bag = read_bag(path, {options.commands, options.states} | ({options.odom} - {''}))
    names = default_robot().joint_names
    cmd, meas = joint_series(bag, options.commands), joint_series(bag, options.states)
    if cmd.time_source != meas.time_source:
        cmd, meas = _receive_times(bag, cmd), _receive_times(bag, meas)
    commands, states = _ordered(cmd, names), _ordered(meas, names)
    if not np.all(np.isfinite(commands)):
        raise MessageTypeError(f'{options.commands} has messages without a position for every '
                               'joint (torque commands are not calibrated)')
    origin = float(cmd.t[0])
    start = origin + options.start if options.start is not None else \
        _motion_start(cmd.t, commands, cmd.topic) - options.lead
    end = min(start + options.duration, float(meas.t[-1]), float(cmd.t[-1]))
    inside = (meas.t >= start) & (meas.t <= end)
    if inside.sum() < MIN_SAMPLES or np.sum(cmd.t <= end) < 2:
        raise NotEnoughDataError(
            f'window {start - origin:.3f}..{end - origin:.3f} s of {path} has '
            f'{int(inside.sum())} samples of {options.states} (need {MIN_SAMPLES}) and '
            f'{int(np.sum(cmd.t <= end))} commands up to its end (need 2)')
    odom = _forward(bag, options.odom, start)
    return CalibrationData(path, names, origin, cmd.t, commands, meas.t, states, start, end,
                           meas.time_source, *(odom or (None, None)))
