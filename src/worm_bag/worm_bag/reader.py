"""
Reading bags into arrays: joint states, odometry, gait status and controller state.

Bags from ``ros2 bag record`` (sqlite3 or mcap, Jazzy metadata) and from our recorder are read
with rosbags' AnyReader; definitions stored in the bag win, the Jazzy + worm_msgs type store
is the fallback. Time of a sample is its header stamp when every message has one, else the
bag's receive time; ``time_source`` says which.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError

from worm_bag.errors import BagReadError, MessageTypeError, MissingTopicError
from worm_common.stamps import stamp_seconds
from worm_dds.typestore import typestore


__all__ = ['BagData', 'ControllerSeries', 'GaitSeries', 'JointSeries', 'OdomSeries', 'read_bag']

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
    try:
        with AnyReader([path], default_typestore=typestore()) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            wanted = [c for c in reader.connections if c.topic in topics]
            messages: dict[str, list[tuple[int, Any]]] = {t: [] for t in topics}
            # No connection asked for: rosbags would read every message (an empty list means
            # all); ``require`` then says which topics the bag has.
            for conn, stamp, raw in reader.messages(connections=wanted) if wanted else ():
                messages[conn.topic].append((stamp, reader.deserialize(raw, conn.msgtype)))
    except (AnyReaderError, ReaderError, OSError, KeyError, ValueError) as err:
        raise BagReadError(f'cannot read bag {path}: {err}') from err
    return BagData(str(path), types, messages)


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


def joint_series(bag: BagData, topic: str) -> JointSeries:
    """Positions of ``topic`` by joint name (first message's order); NaN where absent."""
    msgs = bag.require(topic, JOINT_STATE)
    names = tuple(msgs[0][1].name)
    if not names:
        raise MessageTypeError(f'topic {topic} in bag {bag.path}: first message names no joint')
    t, source = _times(msgs)
    pos = np.vstack([_by_name(names, list(m.name), m.position) for _, m in msgs])
    order = np.argsort(t, kind='stable')
    return JointSeries(topic, t[order], names, pos[order], source)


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
    t_all, _ = _times(msgs)
    laws = list(dict.fromkeys(m.law for _, m in msgs))
    out = []
    for law in laws:
        idx = [k for k, (_, m) in enumerate(msgs) if m.law == law]
        names = tuple(msgs[idx[0]][1].name)
        rows = [msgs[k][1] for k in idx]
        fields = [np.vstack([_by_name(names, list(m.name), getattr(m, f)) for m in rows])
                  for f in ('desired', 'measured', 'error')]
        out.append(ControllerSeries(topic, law, t_all[idx], names, *fields))
    return out
