"""
``/diagnostics`` from pure health rules, in the manner of diagnostic_updater.

A node hands :class:`Diagnostics` a function returning :class:`~worm_description.health.Health`
records (its rules, which live in the cores and are tested there); this module is the one
place they become a ``diagnostic_msgs/DiagnosticArray``. The message classes load when first
used, so glue modules can import this one without a runtime.

Each update also checks that the node is the only publisher of its own output topics (all but
the shared ones, :data:`SHARED_TOPICS`): a second publisher is a second system on the same
domain and namespace, which would mix into every subscriber. It is logged once per topic and
reported as a WARN entry ``<node>: sole publisher`` while it lasts.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import os
from typing import Any

from worm_description.health import Health, Level


__all__ = ['Diagnostics', 'SHARED_TOPICS', 'diagnostic_array', 'other_publishers',
           'publishers_over']

#: Topics many nodes publish by design.
SHARED_TOPICS = frozenset({'/diagnostics', '/tf', '/tf_static', '/rosout', '/parameter_events',
                           '/clock'})

Rules = Callable[[], Iterable[Health]]


def diagnostic_array(healths: Iterable[Health], stamp: Any, prefix: str = '') -> Any:
    """A DiagnosticArray of ``healths`` at ``stamp``; names get ``'<prefix>: '`` if given."""
    from worm_common import messages  # the runtime, loaded when a node first publishes
    statuses = []
    for health in healths:
        name = f'{prefix}: {health.name}' if prefix else health.name
        status = messages.DiagnosticStatus(
            name=name, message=health.message, hardware_id=health.hardware_id,
            values=[messages.KeyValue(key=k, value=v) for k, v in health.values])
        status.level = messages.diagnostic_level(int(health.level))
        statuses.append(status)
    array = messages.DiagnosticArray(status=statuses)
    array.header.stamp = stamp
    return array


def publishers_over(node: Any, limits: dict[str, int]) -> dict[str, int]:
    """The topics of ``limits`` that ``node`` sees more publishers of: topic -> count."""
    counts = {topic: int(node.count_publishers(topic)) for topic in limits}
    return {topic: n for topic, n in counts.items() if n > limits[topic]}


def other_publishers(node: Any) -> dict[str, int]:
    """The node's own output topics that have more publishers than the node's: topic -> count."""
    mine: dict[str, int] = {}
    for publisher in node.publishers:
        topic = publisher.topic_name
        if topic not in SHARED_TOPICS:
            mine[topic] = mine.get(topic, 0) + 1
    return publishers_over(node, mine)


def sole_publisher_health(others: dict[str, int], node_name: str) -> Health:
    """OK, or WARN naming each topic another system also publishes."""
    if not others:
        return Health('sole publisher', Level.OK, 'no other publisher of its topics',
                      hardware_id=node_name)
    domain = os.environ.get('ROS_DOMAIN_ID', '0') or '0'
    listed = ', '.join(f'{t} ({n} publishers)' for t, n in sorted(others.items()))
    return Health('sole publisher', Level.WARN,
                  f'another publisher of {listed}: a second system on ROS_DOMAIN_ID {domain}?',
                  tuple((t, str(n)) for t, n in sorted(others.items())), node_name)


class Diagnostics:
    """Publishes the node's health rules on ``/diagnostics`` every ``period`` seconds."""

    def __init__(self, node: Any, rules: Rules, period: float = 1.0, prefix: str | None = None,
                 topic: str = '/diagnostics') -> None:
        self._node = node
        self._rules = rules
        self._prefix = node.get_name() if prefix is None else prefix
        from worm_common import messages
        self._publisher = node.create_publisher(messages.DiagnosticArray, topic, 10)
        self._timer = node.create_timer(period, self.update)
        self._warned: set[str] = set()

    def update(self) -> None:
        """Evaluate the rules (and the sole-publisher check) and publish them now."""
        stamp = self._node.get_clock().now().to_msg()
        others = other_publishers(self._node)
        for topic in sorted(set(others) - self._warned):
            self._node.get_logger().warning(
                f'another publisher of {topic} appeared ({others[topic]} in all): a second '
                'system on this domain and namespace mixes into every subscriber; give one a '
                'ROS_DOMAIN_ID of its own')
        self._warned |= set(others)
        healths = [*self._rules(), sole_publisher_health(others, self._node.get_name())]
        self._publisher.publish(diagnostic_array(healths, stamp, self._prefix))

    def set_period(self, period: float) -> None:
        """Publish every ``period`` seconds from now on."""
        self._node.destroy_timer(self._timer)
        self._timer = self._node.create_timer(period, self.update)
