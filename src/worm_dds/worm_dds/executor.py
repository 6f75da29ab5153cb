"""
A single-threaded executor with rclpy's API.

It sleeps in a DDS wait set until a subscription has data, the next timer is due, a node changes
or the context shuts down (no busy-waiting).
"""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds.core import WaitSet

from worm_dds.context import Context, get_default_context
from worm_dds.time import ClockType


__all__ = ['ExternalShutdownException', 'SingleThreadedExecutor']

_FOREVER_NS = 3_600_000_000_000
#: Bound on a wait while a timer runs on ROS time (its next call in wall time is unknown).
_SIM_TIME_POLL_NS = 100_000_000


class ExternalShutdownException(Exception):
    """Context has been shutdown."""


class SingleThreadedExecutor:
    """Runs callbacks in the thread that calls spin()."""

    def __init__(self, *, context: Context | None = None) -> None:
        self._context = get_default_context() if context is None else context
        self._nodes: list[Any] = []
        self._lock = threading.Lock()
        self._is_shutdown = False
        self._waitset: WaitSet | None = None
        self._attached: set[int] = set()
        self._guard: Any = None
        self._guard_raised = False
        self._waiting = False
        #: Set by wake(): the entities to wait on must be gathered again.
        self._dirty = True
        self._ready_items: list[Any] = []
        self._timers: list[Any] = []

    @property
    def context(self) -> Context:
        """The executor's context."""
        return self._context

    def add_node(self, node: Any) -> bool:
        """Serve ``node``'s callbacks; False if it was already added."""
        with self._lock:
            if node in self._nodes:
                return False
            self._nodes.append(node)
        node.executor = self
        self.wake()
        return True

    def remove_node(self, node: Any) -> None:
        """Stop serving ``node``."""
        with self._lock:
            if node in self._nodes:
                self._nodes.remove(node)
        node.executor = None
        self.wake()

    def get_nodes(self) -> list[Any]:
        """Nodes served by this executor."""
        with self._lock:
            return list(self._nodes)

    def wake(self) -> None:
        """Interrupt a wait under way so that entity changes are picked up."""
        self._dirty = True
        if self._waiting and self._guard is not None:
            self._raise_guard()

    def _note_raised(self) -> None:
        """The context raised the guard (shutdown, a signal): reset it after the wait."""
        self._guard_raised = True

    def _raise_guard(self) -> None:
        # The guard first, then the flag: a wait that returns in between finds the flag down,
        # leaves the guard and comes back at once to reset it. The other order could leave the
        # guard raised with the flag down after a reset in between: every wait would then
        # return at once (a spinning executor: the recorder, whose main thread subscribes
        # while the executor spins, ran at 30-80 % of a core).
        self._guard.set(True)
        self._guard_raised = True

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        """Stop spinning and forget the nodes."""
        self._is_shutdown = True
        if self._guard is not None:
            self._raise_guard()
        with self._lock:
            nodes, self._nodes = self._nodes, []
        for node in nodes:
            node.executor = None
        return True

    def spin(self) -> None:
        """Execute callbacks until shutdown."""
        while self._context.ok() and not self._is_shutdown:
            self.spin_once()

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait for work (up to ``timeout_sec``; forever if None or negative) and do it."""
        self._waiting = True
        triggered = None
        try:
            waitset = self._prepare()
            timeout_ns = self._timeout_ns(timeout_sec)
            # Looked at after _prepare() made the guard: a shutdown of the executor or the
            # context that came before it found no guard to raise, and would leave this wait
            # asleep (the recorder's spin thread once slept through its close() this way).
            stopping = self._is_shutdown or not self._context.ok()
            if timeout_ns > 0 and not stopping:
                triggered = waitset.wait(timeout_ns)
        finally:
            self._waiting = False
        if self._guard_raised:  # only a wake() raises it: no DDS call on the common path
            self._guard_raised = False
            self._guard.set(False)
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        self._run_ready(triggered)

    def spin_until_future_complete(self, future: Any, timeout_sec: float | None = None) -> None:
        """Spin until ``future.done()`` (a callable attribute) or the timeout."""
        import time
        end = None if timeout_sec is None or timeout_sec < 0 else time.monotonic() + timeout_sec
        while self._context.ok() and not future.done() and not self._is_shutdown:
            left = None if end is None else end - time.monotonic()
            if left is not None and left <= 0:
                return
            self.spin_once(left)

    def _prepare(self) -> WaitSet:
        if self._waitset is None:
            participant = self._context.participant
            self._waitset = WaitSet(participant)
            self._guard = self._context.new_waker(self._note_raised)
            self._waitset.attach(self._guard)
        if not self._dirty:
            return self._waitset
        self._dirty = False  # before gathering: a change meanwhile marks it again
        nodes = self.get_nodes()
        self._ready_items = [item for node in nodes for item in node.subscriptions]
        self._ready_items += [item for node in nodes for item in getattr(node, 'services', ())]
        self._timers = [timer for node in nodes for timer in node.timers]
        wanted = {id(item.condition): item.condition for item in self._ready_items}
        for key in self._attached - set(wanted):
            for entity in list(self._waitset.get_entities()):
                if id(entity) == key:
                    self._waitset.detach(entity)
        for key, cond in wanted.items():
            if key not in self._attached:
                self._waitset.attach(cond)
        self._attached = set(wanted)
        return self._waitset

    def _timeout_ns(self, timeout_sec: float | None) -> int:
        limit = _FOREVER_NS if timeout_sec is None or timeout_sec < 0 else int(timeout_sec * 1e9)
        for timer in self._timers:
            left = timer.time_until_next_call()
            if left is None:
                continue
            sim = timer.clock.clock_type == ClockType.ROS_TIME and getattr(
                timer.clock, 'ros_time_is_active', False)
            limit = min(limit, _SIM_TIME_POLL_NS if sim else max(left, 0))
        return limit

    def _run_ready(self, triggered: int | None) -> None:
        """Serve triggered subscriptions and services, then due timers.

        ``triggered`` is the wait set's count (the guard included), or None to look at all: once
        that many have been served the rest cannot have been triggered at the wait.
        """
        left = len(self._ready_items) if triggered is None else triggered
        for item in self._ready_items:
            if left <= 0:
                break
            if not item.condition.is_triggered():  # no unread sample: skip the take
                continue
            left -= 1
            for msg in item.take():
                item.callback(msg)
            if self._dirty:  # a callback changed the entities: the next spin serves the rest
                return
        for timer in self._timers:
            if timer.is_ready():
                timer.call()
                if self._dirty:
                    return
