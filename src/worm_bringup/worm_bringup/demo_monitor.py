"""
The main job's watcher: a node that waits for the emulated system, starts the gait and follows it.

It subscribes to the system's status topics, publishes one ``gait/command`` (reliable, transient
local) when everything runs, and reports progress until the planner is back home after the
requested cycles.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
import math
import time
from typing import Any, Callable

from worm_common import messages, ros
from worm_common.diagnostics import publishers_over
from worm_common.stamps import stamp_seconds


__all__ = ['RECORDER_NODES', 'REPORT_TOPICS', 'SOLE_TOPICS', 'DemoMonitor', 'GaitRequest']

#: The topics the demo's report reads from the bag (relative to the monitor's namespace).
REPORT_TOPICS = ('gait/status', 'twin/odom', 'joint_states', 'twin/joint_states',
                 'controller/state')
#: Topics one system's nodes publish, one publisher each: a second one is a second system.
SOLE_TOPICS = ('joint_states', 'twin/joint_states', 'joint_commands', 'joint_setpoints',
               'gait/status')
#: Node name prefixes of the recorders the launch files start: ``worm bag record``'s node
#: (worm_bag.runtime_source), or rosbag2's where ``ros2`` is there (worm_bag.record_main).
RECORDER_NODES = ('worm_bag_recorder', 'rosbag2_recorder')

_STATES = {0: 'IDLE', 1: 'RUNNING', 2: 'PAUSED', 3: 'STOPPING', 4: 'HALTED'}


@dataclass(frozen=True)
class GaitRequest:
    """The gait the main job runs."""

    step_length: float
    phase_time: float
    cycles: int


class DemoMonitor(ros.Node):
    """Watches /<ns>/joint_states, twin/joint_states, gait/status; sends the gait command."""

    def __init__(self, namespace: str, say: Callable[[str], None]) -> None:
        super().__init__('worm_demo', namespace=namespace)
        self._say = say
        self.counts = {'joint_states': 0, 'twin/joint_states': 0}
        self.status: Any = None
        self.divergence: Any = None
        self.ran = False
        for topic in self.counts:
            self.create_subscription(messages.JointState, topic, partial(self._count, topic), 10)
        self.create_subscription(messages.GaitStatus, 'gait/status', self._on_status, 10)
        self.create_subscription(messages.TwinDivergence, 'twin/divergence', self._on_div, 10)
        self.odom_stamp = 0.0
        self.create_subscription(messages.Odometry, 'twin/odom', self._on_odom, 10)
        latched = ros.QoSProfile(depth=1, durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self._command = self.create_publisher(messages.GaitCommand, 'gait/command', latched)
        self._last_key: tuple[Any, ...] = ()
        self._statuses = 0
        #: Topics seen with a second publisher during the run: topic -> most publishers.
        self.crowded: dict[str, int] = {}

    def _count(self, topic: str, _msg: Any) -> None:
        self.counts[topic] += 1

    def _on_odom(self, msg: Any) -> None:
        self.odom_stamp = stamp_seconds(msg.header.stamp)

    def odometry_after(self, stamp: float) -> bool:
        """The twin's odometry has reached ``stamp`` [s] (so the bag holds the last cycle)."""
        return self.odom_stamp >= stamp

    def status_stamp(self) -> float:
        """Header stamp of the last gait status [s]."""
        s = self.status
        return 0.0 if s is None else stamp_seconds(s.header.stamp)

    def _on_div(self, msg: Any) -> None:
        self.divergence = msg

    def _on_status(self, msg: Any) -> None:
        self.status = msg
        self._statuses += 1
        if msg.state == 1:
            self.ran = True
        line = (f'gait: {_STATES.get(msg.state, msg.state)} cycle {msg.cycle}/'
                f'{msg.cycles_requested} {msg.phase} {100 * msg.phase_progress:3.0f} %')
        if self.divergence is not None:
            line += f' | twin divergence RMS {math.degrees(self.divergence.rms_total):.2f} deg'
        if msg.reason:
            line += f' | {msg.reason}'
        key = (msg.state, msg.cycle, msg.phase, int(4 * msg.phase_progress), msg.reason)
        if key != self._last_key:
            self._last_key = key
            self._say(line)

    def crowded_topics(self, more_than: int) -> dict[str, int]:
        """The SOLE_TOPICS with more than ``more_than`` publishers: resolved topic -> count."""
        found = publishers_over(self, {self.resolve_topic_name(t): more_than
                                       for t in SOLE_TOPICS})
        if more_than >= 1:
            self.crowded.update(found)
        return found

    def others_in_namespace(self) -> list[str]:
        """Nodes of another system in our namespace (every node there but this one)."""
        ns = self.get_namespace()
        return sorted(f'{n_ns.rstrip("/")}/{name}' for name, n_ns in
                      self.get_node_names_and_namespaces()
                      if n_ns == ns and name != self.get_name())

    def system_up(self) -> bool:
        """Hardware and twin joint states flow, and the planner reports."""
        return all(n > 3 for n in self.counts.values()) and self.status is not None

    def recorder_ready(self) -> bool:
        """
        The recorder (beside us) subscribes to every topic the report reads.

        By the recorder's own subscriptions, not a count: other nodes subscribe to joint_states
        too, and Fast DDS can take seconds to show the recorder a publisher (the report then
        missed the gait's first second of hardware joint states in one run of five).
        """
        for topic in REPORT_TOPICS:
            infos = self.get_subscriptions_info_by_topic(self.resolve_topic_name(topic))
            if not any(i.node_name.startswith(RECORDER_NODES) for i in infos):
                return False
        return True

    def statuses_seen(self) -> int:
        """gait/status messages received so far."""
        return self._statuses

    def start(self, gait: GaitRequest) -> None:
        """Publish the START command."""
        msg = messages.GaitCommand(action=messages.GaitCommand.START,
                                   step_length=float(gait.step_length),
                                   phase_time=float(gait.phase_time), cycles=int(gait.cycles),
                                   direction=messages.GaitCommand.HEAD_FORWARD)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._command.publish(msg)

    def finished(self, gait: GaitRequest) -> bool:
        """The gait ran and the planner is home after the requested cycles."""
        s = self.status
        return self.ran and s is not None and s.state == 0 and s.cycle >= gait.cycles

    def refused(self) -> str:
        """The planner's reason if it refused the command or halted."""
        s = self.status
        return s.reason if s is not None and s.state in (0, 4) and s.reason else ''


def spin_until(executor: Any, done: Callable[[], bool], timeout: float,
               alive: Callable[[], bool]) -> bool:
    """Spin ``executor`` (the monitor's) until ``done()``; False on timeout or ``alive()`` false.

    Raises ExternalShutdownException once SIGINT/SIGTERM shut the context down (a stop).
    """
    end = time.monotonic() + timeout
    while not done():
        if not ros.ok():
            raise ros.ExternalShutdownException()
        if time.monotonic() > end or not alive():
            return False
        executor.spin_once(timeout_sec=0.2)
    return True
