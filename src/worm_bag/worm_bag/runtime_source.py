"""
The recorder's ROS side: a ``MessageSource`` over the active runtime (rclpy or the DDS backend).

Discovery comes from the graph (topic names, types and, from ``get_publishers_info_by_topic``,
the publishers' offered QoS), messages from raw subscriptions whose QoS is compatible with every
publisher, as ``ros2 bag record`` chooses it. An executor thread delivers the serialized
messages; ``close()`` stops it before returning. If that thread fails, the next ``topics()``
raises a BagError saying why: the record loop, which asks for topics twice a second, then closes
the bag and the command reports the failure.

The runtime (``worm_common.ros``) is imported when a source is made, so that the bag tools
import without rclpy or cyclonedds.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import os
import threading
import time
from types import ModuleType
from typing import Any

from worm_bag.errors import BagError
from worm_bag.qos import QosProfile
from worm_bag.source import DiscoveredTopic, RawCallback


__all__ = ['RuntimeSource', 'make_source', 'offered_profile']

#: Reader depth: deep enough that a burst never overruns the recorder.
_DEPTH = 1000


def _runtime() -> ModuleType:
    """``worm_common.ros``, imported on first use (it loads rclpy or cyclonedds)."""
    from worm_common import ros
    return ros


def offered_profile(qos: Any) -> QosProfile:
    """The bag's record of an offered QoS (a QoSProfile of rclpy or the DDS backend).

    Histories other than keep-all (UNKNOWN included) are stored as keep-last of their depth.
    """
    ros = _runtime()
    return QosProfile(
        history='keep_all' if qos.history == ros.HistoryPolicy.KEEP_ALL else 'keep_last',
        depth=int(qos.depth),
        reliability=('best_effort' if qos.reliability == ros.ReliabilityPolicy.BEST_EFFORT
                     else 'reliable'),
        durability=('transient_local' if qos.durability == ros.DurabilityPolicy.TRANSIENT_LOCAL
                    else 'volatile'))


class RuntimeSource:
    """Graph discovery and raw subscriptions through ``worm_common.ros``."""

    def __init__(self, node_name: str = 'worm_bag_recorder') -> None:
        self._ros = ros = _runtime()
        ros.init(args=[])
        self._node = ros.Node(node_name)
        self._executor = ros.node_executor()
        self._executor.add_node(self._node)
        self._subscriptions: list[Any] = []
        self._lock = threading.Lock()
        self._failure: BaseException | None = None
        self._closing = False
        self._waiter = ros.GraphWaiter(self._node.context)
        self._thread = threading.Thread(target=self._spin, daemon=True, name='recorder-spin')
        self._thread.start()
        # What the first subscription to a type costs (its module's import, its definition),
        # paid now while nothing is discovered yet, not between discovery and the first message.
        threading.Thread(target=_warm_up, daemon=True, name='recorder-warm-up').start()

    def _spin(self) -> None:
        try:
            while not self._closing and self._ros.ok():
                self._executor.spin_once(timeout_sec=self._ros.WAKE_S)
        except self._ros.ExternalShutdownException:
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
        found = []
        for name, types in self._node.get_topic_names_and_types():
            if not types or name.startswith('/_'):
                continue
            profiles = tuple(offered_profile(info.qos_profile)
                             for info in self._node.get_publishers_info_by_topic(name))
            if profiles:
                found.append(DiscoveredTopic(name, types[0], profiles))
        return found

    def wait_for_change(self, timeout: float) -> bool:
        """Sleep until discovery changes (True), a signal or shutdown (True) or the timeout.

        Event-driven on the DDS backend; under rclpy it sleeps ``ros.GRAPH_POLL_S`` at most
        and says True (``worm_common.ros.GraphWaiter``), so that the record loop looks at the
        graph that often. True as well once the subscription thread has failed, so that the
        loop's next ``topics()`` reports it.
        """
        return bool(self._waiter.wait(timeout)) or self._failure is not None

    def subscribe(self, topic: DiscoveredTopic, callback: RawCallback) -> None:
        """Deliver every message of ``topic`` to ``callback`` from now on."""
        from worm_common import messages
        ros = self._ros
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
        self._waiter.close()
        self._executor.shutdown()
        self._thread.join(timeout=5.0)
        self._node.destroy_node()
        self._ros.try_shutdown()


def _warm_up() -> None:
    """Load the message classes of the project's topics and the bag's type store."""
    from worm_common import messages
    from worm_dds.typestore import typestore
    typestore()
    for type_name in messages.CLASSES.values():
        try:
            messages.get(type_name)
        except Exception:  # a type this install lacks is met, and reported, when subscribed
            pass


def make_source(args: argparse.Namespace) -> RuntimeSource:
    """The ``worm_bag.sources`` factory ``worm bag record`` uses."""
    return RuntimeSource(f'worm_bag_recorder_{os.getpid()}')
