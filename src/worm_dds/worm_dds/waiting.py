"""
Event-driven waits of command-line tools: a DDS wait set on discovery, matching and shutdown.

``GraphWaiter`` sleeps until the graph changes (its own built-in readers get a sample), one of
the given readers or writers is matched or unmatched, or the context's wakers fire (shutdown,
SIGINT, SIGTERM). ``Context.wait_for`` loops on it; the recorder waits on it for new topics.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import (
    DDSStatus,
    InstanceState,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)


__all__ = ['GraphWaiter']

#: Discovery samples not looked at yet: a change of the graph.
_NEW = SampleState.NotRead | ViewState.Any | InstanceState.Any
#: How long after a wake-up ``GraphWaiter`` looks again [s] (see ``GraphWaiter.wait``).
_SETTLE = 0.1


def _matched_status(entity: Any) -> int:
    """The matched status of a writer (publication) or a reader (subscription)."""
    from cyclonedds.pub import DataWriter
    return (DDSStatus.PublicationMatched if isinstance(entity, DataWriter)
            else DDSStatus.SubscriptionMatched)


class GraphWaiter:
    """A wait set on discovery changes, shutdown, signals and the matching of ``entities``."""

    def __init__(self, context: Any, entities: Sequence[Any] = ()) -> None:
        self._context = context
        participant = context.participant
        self._waitset = WaitSet(participant)
        self._drains = []
        # Readers of its own: their samples' read state is the waiter's alone (a graph query
        # marking a sample read in between must not hide a change from the wait).
        for kind in (BuiltinTopicDcpsParticipant, BuiltinTopicDcpsPublication,
                     BuiltinTopicDcpsSubscription):
            reader = BuiltinDataReader(participant, kind)
            condition = ReadCondition(reader, _NEW)
            self._waitset.attach(condition)
            self._drains.append((reader, condition))
        self._entities = [(entity, _matched_status(entity)) for entity in entities]
        for entity, status in self._entities:
            entity.set_status_mask(status)
            self._waitset.attach(entity)
        self._guard = context.new_waker()
        self._waitset.attach(self._guard)
        self._settling = False

    def wait(self, timeout_sec: float) -> bool:
        """
        Sleep up to ``timeout_sec``; True if something changed (or a wake-up came).

        The built-in readers of one participant are not updated at the same instant, so a
        graph query right after a wake-up may not show the change yet: the wait after one that
        woke lasts at most ``_SETTLE`` and says True, so that the caller looks once more.
        """
        settling, self._settling = self._settling, False
        timeout_ns = max(0, int((min(timeout_sec, _SETTLE) if settling else timeout_sec) * 1e9))
        if not self._waitset.wait(timeout_ns):
            return settling
        self._guard.set(False)
        for reader, condition in self._drains:
            reader.read(N=256, condition=condition)  # seen: no longer triggers the wait
        for entity, status in self._entities:
            entity.take_status(status)
        self._settling = True
        return True

    def close(self) -> None:
        """Stop being woken by shutdown and signals."""
        self._context.drop_waker(self._guard)
