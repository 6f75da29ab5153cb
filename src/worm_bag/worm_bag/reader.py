"""
Reading bags into arrays: joint states, odometry, gait status and controller state.

Bags from ``ros2 bag record`` (sqlite3 or mcap, Jazzy metadata) and from our recorder are read
with rosbags' AnyReader; definitions stored in the bag win, the Jazzy + worm_msgs type store
is the fallback. Time of a sample is its header stamp when every message has one, else the
bag's receive time; ``time_source`` says which.

A malformed sample (names and values of different lengths, a joint missing, a value that is not
finite) is skipped and counted by reason in the series' ``skipped``: it never becomes a number.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError

from worm_bag.errors import BagReadError, MessageTypeError, MissingTopicError
from worm_common.stamps import stamp_seconds
from worm_dds.typestore import typestore


__all__ = ['BagData', 'ControllerSeries', 'GaitSeries', 'JointSeries', 'OdomSeries', 'read_bag',
           'skipped_text']

JOINT_STATE = 'sensor_msgs/msg/JointState'
ODOMETRY = 'nav_msgs/msg/Odometry'
GAIT_STATUS = 'worm_msgs/msg/GaitStatus'
CONTROLLER_STATE = 'worm_msgs/msg/ControllerState'


@dataclass(frozen=True)
class JointSeries:
    """Joint positions of one topic; ``position[k, j]`` is joint ``names[j]`` at ``t[k]``."""

    topic: str
    t: np.ndarray
    names: tuple[str, ...]
    position: np.ndarray
    time_source: str
    #: Samples left out, by reason (see the module docstring).
    skipped: dict[str, int] = field(default_factory=dict)
    #: Samples read, the skipped ones included.
    total: int = 0


@dataclass(frozen=True)
class OdomSeries:
    """Body pose in the plane: x, y [m] and yaw [rad] at ``t``."""

    topic: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray


@dataclass(frozen=True)
class GaitSeries:
    """Gait planner status: state, completed cycles and the running step length η."""

    topic: str
    t: np.ndarray
    state: np.ndarray
    cycle: np.ndarray
    step_length: np.ndarray


@dataclass(frozen=True)
class ControllerSeries:
    """Controller telemetry of one law: desired, measured and error per joint."""

    topic: str
    law: str
    t: np.ndarray
    names: tuple[str, ...]
    desired: np.ndarray
    measured: np.ndarray
    error: np.ndarray
    skipped: dict[str, int] = field(default_factory=dict)
    total: int = 0


@dataclass(frozen=True)
class BagData:
    """Decoded messages of the topics asked for, by topic, plus every topic's type."""

    path: str
    types: dict[str, str]
    messages: dict[str, list[tuple[int, Any]]]

    def require(self, topic: str, msgtype: str) -> list[tuple[int, Any]]:
        """The messages of ``topic``; MissingTopicError or MessageTypeError if unusable."""
        if topic not in self.types:
            have = ', '.join(f'{t} [{m}]' for t, m in sorted(self.types.items())) or 'none'
            raise MissingTopicError(f'topic {topic} is not in bag {self.path}; it has: {have}')
        if self.types[topic] != msgtype:
            raise MessageTypeError(
                f'topic {topic} in bag {self.path} is {self.types[topic]}, need {msgtype}')
        msgs = self.messages.get(topic, [])
        if not msgs:
            raise MissingTopicError(f'topic {topic} in bag {self.path} has no messages')
        return msgs

    def has(self, topic: str, msgtype: str) -> bool:
        """True if ``topic`` is there with ``msgtype`` and at least one message."""
        return self.types.get(topic) == msgtype and bool(self.messages.get(topic))


def read_bag(path: str | Path, topics: set[str]) -> BagData:
    """Decode the messages of ``topics`` (those present) from the bag directory ``path``."""
    path = Path(path)
    if not path.exists():
        raise BagReadError(f'bag {path} does not exist')
    types: dict[str, str] = {}
    try:
        with AnyReader([path], default_typestore=typestore()) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            wanted = [c for c in reader.connections if c.topic in topics]
            messages: dict[str, list[tuple[int, Any]]] = {t: [] for t in topics}
            # No connection asked for: rosbags would read every message (an empty list means
            # all); ``require`` then says which topics the bag has.
            for conn, stamp, raw in reader.messages(connections=wanted) if wanted else ():
                messages[conn.topic].append((stamp, reader.deserialize(raw, conn.msgtype)))
    except KeyError as err:   # rosbags: a type with no definition, in the bag or the store
        name = str(err.args[0]) if err.args else ''
        users = sorted(t for t, m in types.items() if m == name)
        where = f' (topic {", ".join(users)})' if users else ''
        raise BagReadError(f'cannot read bag {path}: message type {name!r}{where} has no '
                           'definition in the bag, in Jazzy or in worm_msgs') from err
    except (AnyReaderError, ReaderError, OSError, ValueError) as err:
        raise BagReadError(f'cannot read bag {path}: {_one_line(err)}') from err
    return BagData(str(path), types, messages)


def _one_line(err: Exception) -> str:
    """Rosbags' error text on one line: YAML errors span several, with a caret drawing."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    text = lines[0] if lines else type(err).__name__
    for line in lines[1:]:
        if line.startswith('in "') and 'line' in line:   # where YAML stopped: keep it
            text += f' ({line.split(",", 1)[1].strip().rstrip(":")})'
            break
        if not line.startswith('^'):
            text += f': {line}'
    return text


def _times(msgs: list[tuple[int, Any]]) -> tuple[np.ndarray, str]:
    stamps = np.array([stamp_seconds(m.header.stamp) for _, m in msgs])
    if stamps.size and np.all(stamps > 0):
        return stamps, 'header'
    return np.array([s * 1e-9 for s, _ in msgs]), 'receive'


def _by_name(names: tuple[str, ...], msg_names: list[str], values: Any) -> np.ndarray:
    row = np.full(len(names), np.nan)
    index = {n: i for i, n in enumerate(names)}
    for name, value in zip(msg_names, values, strict=False):
        if name in index:
            row[index[name]] = value
    return row


def _row(names: tuple[str, ...], msg_names: list[str], values: Any) -> tuple[np.ndarray | None,
                                                                            str]:
    """The values of ``names`` from one sample, or None and why the sample is malformed."""
    if len(values) != len(msg_names):
        return None, 'names and values differ in length'
    if not set(names) <= set(msg_names):
        return None, 'a joint missing'
    row = _by_name(names, msg_names, values)
    if not np.all(np.isfinite(row)):
        return None, 'a value not finite'
    return row, ''


Rows = Callable[[Any], list[tuple[np.ndarray | None, str]]]


def _usable(msgs: list[tuple[int, Any]], rows_of: Rows
            ) -> tuple[list[tuple[int, Any]], list[list[np.ndarray]], dict[str, int]]:
    """The samples whose every row is usable, their rows, and the others counted by reason."""
    skipped: Counter[str] = Counter()
    kept: list[tuple[int, Any]] = []
    rows: list[list[np.ndarray]] = []
    for stamp, m in msgs:
        fields = rows_of(m)
        values = [r for r, _ in fields if r is not None]
        if len(values) < len(fields):
            skipped[next(w for r, w in fields if r is None)] += 1
            continue
        kept.append((stamp, m))
        rows.append(values)
    return kept, rows, dict(skipped)


def _controller_rows(names: tuple[str, ...], m: Any) -> list[tuple[np.ndarray | None, str]]:
    return [_row(names, list(m.name), list(getattr(m, f)))
            for f in ('desired', 'measured', 'error')]


def skipped_text(skipped: dict[str, int], total: int) -> str:
    """``3 of 120 samples skipped (2 names and values differ in length, 1 a value not finite)``."""
    n = sum(skipped.values())
    reasons = ', '.join(f'{count} {why}' for why, count in sorted(skipped.items()))
    return f'{n} of {total} samples skipped ({reasons})'


def joint_series(bag: BagData, topic: str) -> JointSeries:
    """Positions of ``topic`` by joint name (first message's order); malformed samples skipped."""
    msgs = bag.require(topic, JOINT_STATE)
    names = tuple(msgs[0][1].name)
    if not names:
        raise MessageTypeError(f'topic {topic} in bag {bag.path}: first message names no joint')
    kept, rows, skipped = _usable(msgs, lambda m: [_row(names, list(m.name), list(m.position))])
    if not kept:
        raise MessageTypeError(f'topic {topic} in bag {bag.path} has no usable sample: '
                               f'{skipped_text(skipped, len(msgs))}')
    t, source = _times(kept)
    pos = np.vstack([r[0] for r in rows])
    order = np.argsort(t, kind='stable')
    return JointSeries(topic, t[order], names, pos[order], source, skipped, len(msgs))


def odom_series(bag: BagData, topic: str) -> OdomSeries:
    """Planar pose of ``topic``."""
    msgs = bag.require(topic, ODOMETRY)
    t, _ = _times(msgs)
    p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for _, m in msgs])
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x,
                   m.pose.pose.orientation.y, m.pose.pose.orientation.z] for _, m in msgs])
    yaw = np.arctan2(2 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]),
                     1 - 2 * (q[:, 2] ** 2 + q[:, 3] ** 2))
    order = np.argsort(t, kind='stable')
    return OdomSeries(topic, t[order], p[order, 0], p[order, 1], yaw[order])


def gait_series(bag: BagData, topic: str) -> GaitSeries:
    """Planner state, cycle counter and step length of ``topic``."""
    msgs = bag.require(topic, GAIT_STATUS)
    t, _ = _times(msgs)
    order = np.argsort(t, kind='stable')
    state = np.array([m.state for _, m in msgs])[order]
    cycle = np.array([m.cycle for _, m in msgs])[order]
    step = np.array([m.step_length for _, m in msgs])[order]
    return GaitSeries(topic, t[order], state, cycle, step)


def controller_series(bag: BagData, topic: str) -> list[ControllerSeries]:
    """One series per control law found on ``topic``, in order of first appearance."""
    msgs = bag.require(topic, CONTROLLER_STATE)
    laws = list(dict.fromkeys(m.law for _, m in msgs))
    out = []
    for law in laws:
        of_law = [(stamp, m) for stamp, m in msgs if m.law == law]
        names = tuple(of_law[0][1].name)
        kept, rows, skipped = _usable(of_law, partial(_controller_rows, names))
        if not kept:
            raise MessageTypeError(f'topic {topic} in bag {bag.path}, law {law}: no usable '
                                   f'sample: {skipped_text(skipped, len(of_law))}')
        t, _ = _times(kept)
        desired, measured, error = (np.vstack([r[k] for r in rows]) for k in range(3))
        out.append(ControllerSeries(topic, law, t, names, desired, measured, error,
                                    skipped, len(of_law)))
    return out
