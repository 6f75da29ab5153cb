"""
The recorder's ROS side: a ``MessageSource`` over the active runtime (rclpy or the DDS backend).

Discovery comes from the graph (topic names, types and the publishers' offered QoS), messages from
raw subscriptions whose QoS is compatible with every publisher, as ``ros2 bag record`` chooses it.
An executor thread delivers the serialized messages; ``close()`` stops it before returning. If
that thread fails, the next ``topics()`` raises a BagError saying why: the record loop, which
asks for topics twice a second, then closes the bag and the command reports the failure.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import os
import threading
import time
from typing import Any

from worm_bag.errors import BagError
from worm_bag.qos import QosProfile
from worm_bag.source import DiscoveredTopic, RawCallback
from worm_common import messages, ros


__all__ = ['RuntimeSource', 'make_source']

#: Reader depth: deep enough that a burst never overruns the recorder.
_DEPTH = 1000


def _offered_dds(node: Any, topic: str) -> tuple[QosProfile, ...]:
    from cyclonedds.qos import Policy
    out = []
    for kind, name, _type, sample in node.context.graph.endpoints():
        if kind != 'pub' or name != 'rt' + topic:
            continue
        qos = sample.qos
        history = qos[Policy.History] if Policy.History in qos else None
        keep_all = history == Policy.History.KeepAll
        out.append(QosProfile(
            history='keep_all' if keep_all else 'keep_last',
            depth=0 if keep_all or history is None else int(history.depth),
            reliability=('best_effort' if qos[Policy.Reliability] ==
                         Policy.Reliability.BestEffort else 'reliable'),
            durability=('transient_local' if qos[Policy.Durability] ==
                        Policy.Durability.TransientLocal else 'volatile')))
    return tuple(out)


def _offered_rclpy(node: Any, topic: str) -> tuple[QosProfile, ...]:
    out = []
    for info in node.get_publishers_info_by_topic(topic):
        q = info.qos_profile
        out.append(QosProfile(
            history='keep_all' if q.history == ros.HistoryPolicy.KEEP_ALL else 'keep_last',
            depth=int(q.depth),
            reliability=('best_effort' if q.reliability == ros.ReliabilityPolicy.BEST_EFFORT
                         else 'reliable'),
            durability=('transient_local' if q.durability == ros.DurabilityPolicy.TRANSIENT_LOCAL
                        else 'volatile')))
    return tuple(out)


class RuntimeSource:
    """Graph discovery and raw subscriptions through ``worm_common.ros``."""

    def __init__(self, node_name: str = 'worm_bag_recorder') -> None:
        ros.init(args=[])
        self._node = ros.Node(node_name)
        self._executor = ros.SingleThreadedExecutor()
        self._executor.add_node(self._node)
        self._subscriptions: list[Any] = []
        self._lock = threading.Lock()
        self._failure: BaseException | None = None
        self._closing = False
        self._waiter: Any = None
        self._thread = threading.Thread(target=self._spin, daemon=True, name='recorder-spin')
        self._thread.start()

    def _spin(self) -> None:
        try:
            self._executor.spin()
        except ros.ExternalShutdownException:
            pass
        except Exception as err:  # kept for topics(), which raises it in the record loop
            self._failure = err
            return
        if not self._closing:  # spin returns only when close() or a shutdown stops it
            self._failure = RuntimeError('the ROS context was shut down')

    def topics(self) -> Sequence[DiscoveredTopic]:
        """Topics with at least one publisher now, with their offered QoS.

        Raises BagError if the thread that delivers the messages has stopped.
        """
        if self._failure is not None:
            err = self._failure
            raise BagError(f'recording stopped: the subscription thread failed: '
                           f'{type(err).__name__}: {err}') from err
        offered = _offered_rclpy if ros.BACKEND == 'rclpy' else _offered_dds
        found = []
        for name, types in self._node.get_topic_names_and_types():
            if not types or name.startswith('/_'):
                continue
            profiles = offered(self._node, name)
            if profiles:
                found.append(DiscoveredTopic(name, types[0], profiles))
        return found

    def wait_for_change(self, timeout: float) -> bool:
        """Sleep until discovery changes (True), a signal or shutdown (True) or the timeout.

        Event-driven on the DDS backend; under rclpy it sleeps out the timeout and says True,
        so that the record loop looks at the graph every time. True as well once the
        subscription thread has failed, so that the loop's next ``topics()`` reports it.
        """
        if ros.BACKEND != 'dds':
            time.sleep(timeout)
            return True
        if self._waiter is None:
            from worm_common.dds.waiting import GraphWaiter
            self._waiter = GraphWaiter(self._node.context)
        return bool(self._waiter.wait(timeout)) or self._failure is not None

    def subscribe(self, topic: DiscoveredTopic, callback: RawCallback) -> None:
        """Deliver every message of ``topic`` to ``callback`` from now on."""
        offered = topic.offered_qos
        reliable = all(q.reliability == 'reliable' for q in offered)
        latched = bool(offered) and all(q.durability == 'transient_local' for q in offered)
        qos = ros.QoSProfile(
            depth=_DEPTH,
            reliability=(ros.ReliabilityPolicy.RELIABLE if reliable
                         else ros.ReliabilityPolicy.BEST_EFFORT),
            durability=(ros.DurabilityPolicy.TRANSIENT_LOCAL if latched
                        else ros.DurabilityPolicy.VOLATILE))
        name = topic.name

        def deliver(data: bytes) -> None:
            callback(name, bytes(data), time.time_ns())
        with self._lock:
            self._subscriptions.append(self._node.create_subscription(
                messages.get(topic.type_name), name, deliver, qos, raw=True))

    def close(self) -> None:
        """Stop every subscription and the executor; no callback runs after this returns."""
        self._closing = True
        if self._waiter is not None:
            self._waiter.close()
        self._executor.shutdown()
        self._thread.join(timeout=5.0)
        self._node.destroy_node()
        ros.try_shutdown()


def make_source(args: argparse.Namespace) -> RuntimeSource:
    """The ``worm_bag.sources`` factory ``worm bag record`` uses."""
    return RuntimeSource(f'worm_bag_recorder_{os.getpid()}')
