"""Synthetic runs written with plain rosbags (as a ``ros2 bag record`` bag would be)."""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from worm_dds.typestore import typestore


JOINTS = tuple(f'joint_{i}' for i in range(1, 6))


@dataclass
class Run:
    """What is planted in a synthetic run."""

    lag: float = 0.12  # a(t) = b(t − lag): the hardware lags the twin
    offset: tuple[float, ...] = (0.01, -0.02, 0.03, 0.0, 0.015)  # b − a once lag removed [rad]
    noise: float = 0.002
    duration: float = 12.0
    eta: float = 0.02  # commanded step length [m]
    actual: float = 0.016  # head displacement per cycle [m]
    cycle_time: float = 3.0
    controller_error: tuple[float, ...] = (0.01, -0.02, 0.005, 0.0, 0.03)
    a_names: tuple[str, ...] = JOINTS
    b_names: tuple[str, ...] = JOINTS
    start: float = 1_700_000_000.0
    extra: dict = field(default_factory=dict)


def q(t: np.ndarray) -> np.ndarray:
    """A smooth gait-like trajectory per joint [rad] (not periodic in the window)."""
    k = np.arange(5)
    return 0.5 * np.sin(2 * np.pi * (0.23 + 0.05 * k) * t[:, None] + k) \
        + 0.2 * np.sin(2 * np.pi * 0.61 * t[:, None] + 2 * k)


def _header(store, t: float):
    sec = int(t)
    return store.types['std_msgs/msg/Header'](
        store.types['builtin_interfaces/msg/Time'](sec, int(round((t - sec) * 1e9))), '')


def _joint_state(store, t, names, pos):
    z = np.zeros(len(names))
    return store.types['sensor_msgs/msg/JointState'](_header(store, t), list(names),
                                                      np.asarray(pos, float), z, z)


def _odom(store, t, x):
    ts = store.types
    pose = ts['geometry_msgs/msg/Pose'](ts['geometry_msgs/msg/Point'](x, 0.0, 0.0),
                                        ts['geometry_msgs/msg/Quaternion'](0.0, 0.0, 0.0, 1.0))
    twist = ts['geometry_msgs/msg/Twist'](ts['geometry_msgs/msg/Vector3'](0.0, 0.0, 0.0),
                                          ts['geometry_msgs/msg/Vector3'](0.0, 0.0, 0.0))
    return ts['nav_msgs/msg/Odometry'](
        _header(store, t), 'base_link',
        ts['geometry_msgs/msg/PoseWithCovariance'](pose, np.zeros(36)),
        ts['geometry_msgs/msg/TwistWithCovariance'](twist, np.zeros(36)))


def _gait(store, t, cycle, eta):
    return store.types['worm_msgs/msg/GaitStatus'](_header(store, t), 1, cycle, 0, 'home->A',
                                                    0.0, 0.4, eta, '')


def _controller(store, t, law, desired, error):
    return store.types['worm_msgs/msg/ControllerState'](
        _header(store, t), law, 'servo', list(JOINTS), desired, desired - error, error,
        desired, [], False)


def messages(run: Run, rng: np.random.Generator):
    """(topic, type, time, message) of a whole synthetic run, hardware vs twin in one bag."""
    store = typestore()
    out = []
    t_a = np.arange(0.0, run.duration, 0.01)
    t_a = t_a + rng.uniform(-5e-4, 5e-4, t_a.size)  # jittered hardware sampling
    t_b = np.arange(0.003, run.duration, 0.02)
    a = q(t_a - run.lag) + rng.normal(0, run.noise, (t_a.size, 5))
    b = q(t_b) + np.array(run.offset)
    for t, p in zip(t_a, a, strict=True):
        out.append(('/worm/joint_states', 'sensor_msgs/msg/JointState', t,
                    _joint_state(store, run.start + t, run.a_names, p)))
    for t, p in zip(t_b, b, strict=True):
        out.append(('/worm/twin/joint_states', 'sensor_msgs/msg/JointState', t,
                    _joint_state(store, run.start + t, run.b_names, p)))
    t_o = np.arange(0.0, run.duration, 0.05)
    x = run.actual * np.floor(t_o / run.cycle_time) + run.actual * np.clip(
        (t_o % run.cycle_time) / run.cycle_time, 0, 1) ** 3
    for t, xv in zip(t_o, x, strict=True):
        out.append(('/worm/odom', 'nav_msgs/msg/Odometry', t, _odom(store, run.start + t, xv)))
    for t in np.arange(0.0, run.duration, 0.1):
        cycle = int(np.floor(t / run.cycle_time + 1e-9))
        out.append(('/worm/gait/status', 'worm_msgs/msg/GaitStatus', t,
                    _gait(store, run.start + t, cycle, run.eta)))
    err = np.array(run.controller_error)
    for t in np.arange(0.0, run.duration, 0.02):
        law = 'pd' if t < run.duration / 2 else 'pid'
        out.append(('/worm/controller/state', 'worm_msgs/msg/ControllerState', t,
                    _controller(store, run.start + t, law, q(np.array([t]))[0], err)))
    return out


def write_bag(path: Path, msgs, storage: str = 'sqlite3') -> Path:
    """Write ``msgs`` with rosbags' own Writer (version 9), as an outside tool would."""
    store = typestore()
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns = {}
        for topic, msgtype, t, msg in sorted(msgs, key=lambda m: m[2]):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=store)
            stamp = int((1_700_000_000.0 + t) * 1e9)
            writer.write(conns[topic], stamp, store.serialize_cdr(msg, msgtype))
    return path


@pytest.fixture
def synthetic_bag(tmp_path):
    """Factory: ``synthetic_bag(run=Run(), storage='sqlite3', drop=())`` -> bag path."""
    def make(run: Run | None = None, storage: str = 'sqlite3', drop=(), name='run'):
        msgs = [m for m in messages(run or Run(), np.random.default_rng(11)) if m[0] not in drop]
        return write_bag(tmp_path / name, msgs, storage)
    return make


@pytest.fixture
def planted():
    """The Run class, to plant other values."""
    return Run


@pytest.fixture
def bag_kit():
    """Synthetic-run pieces: ``Run``, ``messages(run, rng)``, ``write_bag(path, msgs)``."""
    from types import SimpleNamespace
    return SimpleNamespace(Run=Run, messages=messages, write_bag=write_bag)
