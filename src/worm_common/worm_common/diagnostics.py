"""
``/diagnostics`` from pure health rules, in the manner of diagnostic_updater.

A node hands :class:`Diagnostics` a function returning :class:`~worm_description.health.Health`
records (its rules, which live in the cores and are tested there); this module is the one
place they become a ``diagnostic_msgs/DiagnosticArray``. The message classes load when first
used, so glue modules can import this one without a runtime.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from worm_description.health import Health


__all__ = ['Diagnostics', 'diagnostic_array']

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

    def update(self) -> None:
        """Evaluate the rules and publish them now."""
        stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(diagnostic_array(self._rules(), stamp, self._prefix))

    def set_period(self, period: float) -> None:
        """Publish every ``period`` seconds from now on."""
        self._node.destroy_timer(self._timer)
        self._timer = self._node.create_timer(period, self.update)
