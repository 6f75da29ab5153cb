"""
Translation between the twin core's outputs and ROS messages, for the twin node, and their topics.

The builders import :mod:`worm_common.messages` when called (not at import), so this module loads
without a ROS runtime like the cores do; :func:`joint_vector` (incoming JointState → core order)
is pure. Stamps are nanoseconds (the node clock's, or the sim time's as fast as possible), set
with :func:`worm_common.stamps.stamp_header`. Conventions:
sensor_msgs/Range per REP 117 (the core already gives ±inf); nav_msgs/Odometry pose in ``odom``,
twist in ``base_link``; worm_msgs/TwinDivergence ``error`` is twin − hardware, as the message
defines it (the core's :class:`DivergenceReport` holds measured − twin).
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
import math
from typing import Any

from worm_common.stamps import stamp_header
from worm_sim.config import ControlKind, TwinConfig, TwinMode
from worm_sim.divergence import DivergenceReport
from worm_sim.errors import CommandError
from worm_sim.sensor import RangeReading
from worm_sim.twin import JointStateOut, Odometry, TwinOutput
from worm_sim.twin_loop import Pace


__all__ = ['BASE_FRAME', 'ODOM_FRAME', 'RANGE_FRAME', 'clock_msg', 'command_vectors',
           'divergence_msg', 'joint_state_msg', 'joint_vector', 'measured_vectors',
           'odometry_msg', 'output_topics', 'outputs', 'range_msg', 'tf_msg']

ODOM_FRAME = 'odom'
BASE_FRAME = 'base_link'
RANGE_FRAME = 'range_link'


def _m() -> Any:
    from worm_common import messages
    return messages


def joint_vector(names: Sequence[str], values: Sequence[float], expected: Sequence[str],
                 what: str) -> list[float]:
    """
    ``values`` reordered to ``expected`` by ``names``; CommandError saying what is wrong.

    Every expected joint must be named exactly once and nothing else (as the bus node requires:
    in mode twin an unnamed command the twin took in order would move the twin, not the robot).
    Values must be finite.
    """
    names, values = list(names), [float(v) for v in values]
    if not names:
        raise CommandError(f'{what}: names no joint ({len(values)} values)')
    if len(names) != len(values):
        raise CommandError(f'{what}: {len(names)} names but {len(values)} values')
    unknown = [n for n in names if n not in expected]
    if unknown:
        raise CommandError(f'{what}: unknown joint(s) {unknown}; expected {list(expected)}')
    missing = [n for n in expected if n not in names]
    if missing or len(set(names)) != len(names):
        raise CommandError(f'{what}: needs each of {list(expected)} once, got {names}')
    by_name = dict(zip(names, values, strict=True))
    out = [by_name[n] for n in expected]
    if not all(math.isfinite(v) for v in out):
        raise CommandError(f'{what}: non-finite value in {out}')
    return out


def command_vectors(msg: Any, expected: Sequence[str], control: ControlKind
                    ) -> tuple[list[float] | None, list[float] | None]:
    """(positions, efforts) of a joint_commands message: the field ``control`` reads, else None."""
    if control is ControlKind.SERVO:
        return joint_vector(msg.name, msg.position, expected, 'joint_commands position'), None
    return None, joint_vector(msg.name, msg.effort, expected, 'joint_commands effort')


def measured_vectors(msg: Any, expected: Sequence[str], velocity: bool
                     ) -> tuple[list[float], list[float] | None]:
    """(positions, velocities) of a measured joint_states message; velocities if asked and sent."""
    q = joint_vector(msg.name, msg.position, expected, 'joint_states position')
    if not (velocity and len(msg.velocity)):
        return q, None
    return q, joint_vector(msg.name, msg.velocity, expected, 'joint_states velocity')


def joint_state_msg(names: Sequence[str], joints: JointStateOut, ns: int) -> Any:
    """sensor_msgs/JointState at ``ns``: position, velocity and effort in ``names``' order."""
    return stamp_header(_m().JointState(name=list(names), position=list(joints.position),
                                        velocity=list(joints.velocity),
                                        effort=list(joints.effort)), ns)


def range_msg(reading: RangeReading, ns: int, frame_id: str = RANGE_FRAME) -> Any:
    """sensor_msgs/Range from a reading (ULTRASOUND, ±inf per REP 117)."""
    msg = _m().Range(radiation_type=int(reading.radiation_type),
                     field_of_view=float(reading.field_of_view),
                     min_range=float(reading.min_range), max_range=float(reading.max_range),
                     range=float(reading.range))
    msg.header.frame_id = frame_id
    return stamp_header(msg, ns)


def odometry_msg(odom: Odometry, ns: int, frame_id: str = ODOM_FRAME,
                 child_frame_id: str = BASE_FRAME) -> Any:
    """nav_msgs/Odometry: pose of base_link in odom, twist in base_link (no covariance)."""
    msg = stamp_header(_m().Odometry(child_frame_id=child_frame_id), ns)
    msg.header.frame_id = frame_id
    pose, twist = msg.pose.pose, msg.twist.twist
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in odom.position)
    o = pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in odom.orientation)
    twist.linear.x, twist.linear.y, twist.linear.z = (float(v) for v in odom.linear)
    twist.angular.x, twist.angular.y, twist.angular.z = (float(v) for v in odom.angular)
    return msg


def tf_msg(odom: Odometry, ns: int, frame_id: str = ODOM_FRAME,
           child_frame_id: str = BASE_FRAME) -> Any:
    """tf2_msgs/TFMessage with the one transform odom → base_link."""
    m = _m()
    t = stamp_header(m.TransformStamped(child_frame_id=child_frame_id), ns)
    t.header.frame_id = frame_id
    tr, rot = t.transform.translation, t.transform.rotation
    tr.x, tr.y, tr.z = (float(v) for v in odom.position)
    rot.x, rot.y, rot.z, rot.w = (float(v) for v in odom.orientation)
    return m.TFMessage(transforms=[t])


def divergence_msg(names: Sequence[str], report: DivergenceReport, window: float,
                   ns: int, pace: Pace | None = None) -> Any:
    """worm_msgs/TwinDivergence; ``error`` is twin − hardware (the report's negated)."""
    pace = pace or Pace()
    msg = _m().TwinDivergence(
        name=list(names), error=[-float(e) for e in report.error],
        rms=[float(v) for v in report.rms], max_abs=[float(v) for v in report.max_abs],
        rms_total=float(report.rms_all), max_total=float(report.max_all),
        lag=float(report.lag), window=float(window), keeping_time=pace.keeping_time,
        real_time_factor=float(pace.real_time_factor), dropped=float(pace.dropped))
    return stamp_header(msg, ns)


def clock_msg(stamp: Any) -> Any:
    """rosgraph_msgs/Clock at ``stamp``, the ``builtin_interfaces/Time`` of a stamped output."""
    return _m().Clock(clock=stamp)


def outputs(names: Sequence[str], out: TwinOutput, ns: int, window: float, pace: Pace,
            wanted: Collection[str]) -> Iterator[tuple[str, Any]]:
    """
    One tick's messages at ``ns`` as (output, message), in publishing order (``clock`` first).

    Outputs: clock, joints, odom, tf, range, divergence. Only those in ``wanted`` are built,
    ``range`` only when a reading was due and ``divergence`` only when there is a report (over a
    ``window`` [s]), with the loop's ``pace`` as of this tick (:attr:`TickLoop.pace`).
    """
    joints = joint_state_msg(names, out.joints, ns)
    if 'clock' in wanted:
        yield 'clock', clock_msg(joints.header.stamp)
    if 'joints' in wanted:
        yield 'joints', joints
    if 'odom' in wanted:
        yield 'odom', odometry_msg(out.odometry, ns)
    if 'tf' in wanted:
        yield 'tf', tf_msg(out.odometry, ns)
    if 'range' in wanted and out.range is not None:
        yield 'range', range_msg(out.range, ns)
    if 'divergence' in wanted and out.divergence is not None:
        yield 'divergence', divergence_msg(names, out.divergence, window, ns, pace)


def output_topics(config: TwinConfig) -> dict[str, str]:
    """
    The node's outputs and their relative topics, in :func:`outputs`' names.

    Joint states and odometry move under ``twin/`` where the hardware publishes its own; /tf if
    ``publish_tf``, /clock as fast as possible, the divergence in mode twin.
    """
    mode = config.mode
    topics = {'joints': 'joint_states' if mode is TwinMode.SIM else 'twin/joint_states',
              'odom': 'twin/odom' if mode is TwinMode.TWIN else 'odom', 'range': 'range'}
    if config.publish_tf:
        topics['tf'] = '/tf'
    if not config.real_time:
        topics['clock'] = '/clock'
    if mode is TwinMode.TWIN:
        topics['divergence'] = 'twin/divergence'
    return topics
