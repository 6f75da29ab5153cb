"""
Where recorded messages come from: the ``MessageSource`` protocol and the record loop.

The runtime (``worm_common.ros``) plugs in a source that discovers topics on the graph and
subscribes with raw (serialized) callbacks; tests and benches plug in in-process sources. The
loop adds a topic to the bag the first time discovery shows it, so a named topic without a
publisher yet is recorded from the moment one appears, with the type discovery reports.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
import threading
import time
from typing import Protocol, TextIO

from worm_bag.errors import BagError, BagTopicError, BagWriteError
from worm_bag.qos import QosProfile
from worm_bag.recorder import BagRecorder, format_progress, RecorderStats


__all__ = ['DiscoveredTopic', 'MessageSource', 'RawCallback', 'RecordSession', 'run_record']

#: ``callback(topic, serialized_cdr, receive_time_ns)``; may be called from any thread.
RawCallback = Callable[[str, bytes, int], None]


@dataclass(frozen=True)
class DiscoveredTopic:
    """A topic as discovery reports it: name, type and the publishers' offered QoS."""

    name: str
    type_name: str
    offered_qos: tuple[QosProfile, ...] = ()
    #: ros2msg text and RIHS01 hash, needed only for types outside the type store.
    msgdef: str | None = None
    type_hash: str | None = None


class MessageSource(Protocol):
    """A subscription source: discovery plus raw subscriptions."""

    def topics(self) -> Sequence[DiscoveredTopic]:
        """Topics that have at least one publisher now."""
        ...

    def subscribe(self, topic: DiscoveredTopic, callback: RawCallback) -> None:
        """Deliver every message of ``topic`` to ``callback`` from now on."""
        ...

    def close(self) -> None:
        """Stop every subscription; no callback runs after this returns."""
        ...


@dataclass
class RecordSession:
    """Matches discovered topics against the selection and wires them to the recorder."""

    recorder: BagRecorder
    source: MessageSource
    #: Topic names to record; empty with ``record_all`` records every topic.
    names: tuple[str, ...] = ()
    record_all: bool = False
    #: Messages that could not be written (disk error); the CLI reports them.
    errors: list[str] = field(default_factory=list)
    #: Seconds from the last look at the graph that did not show a topic (the session's start
    #: for one there at the first look) to its first message: how late recording started, at
    #: most, after its publisher was discovered.
    start_delay: dict[str, float] = field(default_factory=dict)
    clock: Callable[[], float] = time.monotonic
    #: Topics that cannot be recorded, with why (said once; the recording goes on without).
    refused: dict[str, str] = field(default_factory=dict)
    _subscribed: set[str] = field(default_factory=set)
    _unseen_since: dict[str, float] = field(default_factory=dict)
    _last_look: float | None = None

    def __post_init__(self) -> None:
        if not self.names and not self.record_all:
            raise BagTopicError('name at least one topic or choose --all')

    def poll(self) -> list[DiscoveredTopic]:
        """Subscribe to newly discovered matching topics; returns the new ones."""
        new = []
        looked, self._last_look = self._last_look, self.clock()
        for topic in self.source.topics():
            if topic.name in self._subscribed or topic.name in self.refused:
                continue
            if not (self.record_all or topic.name in self.names):
                continue
            try:
                self.recorder.add_topic(topic.name, topic.type_name, topic.offered_qos,
                                        msgdef=topic.msgdef, type_hash=topic.type_hash)
            except BagTopicError as err:   # one topic the bag cannot take: the rest go on
                self.refused[topic.name] = str(err)
                continue
            self._unseen_since[topic.name] = self._last_look if looked is None else looked
            self.source.subscribe(topic, self._on_message)
            self._subscribed.add(topic.name)
            new.append(topic)
        return new

    def waiting_for(self) -> list[str]:
        """Named topics not seen yet."""
        return [n for n in self.names if n not in self._subscribed]

    def _on_message(self, topic: str, data: bytes, receive_time_ns: int) -> None:
        if topic not in self.start_delay and topic in self._unseen_since:
            self.start_delay[topic] = self.clock() - self._unseen_since[topic]
        try:
            self.recorder.write(topic, data, receive_time_ns)
        except BagError as err:
            if not self.errors:
                self.errors.append(str(err))


def run_record(session: RecordSession, stop: threading.Event, *,
               discovery_period: float = 0.5, progress_period: float = 1.0,
               progress: TextIO | None = None,
               clock: Callable[[], float] = time.monotonic) -> RecorderStats:
    """
    Record until ``stop`` is set or a write fails; always closes source and bag.

    ``stop`` is what the CLI's SIGINT/SIGTERM handlers set. Progress goes to ``progress`` at
    most every ``progress_period`` seconds. Raises the first write error after closing.
    """
    recorder = session.recorder
    last_progress = clock()
    # A source that can sleep until discovery changes (the runtime's) is asked for topics only
    # then; the others every ``discovery_period``.
    wait_for_change = getattr(session.source, 'wait_for_change', None)
    changed = True
    try:
        while not stop.is_set() and not session.errors:
            refused = len(session.refused)
            for topic in session.poll() if changed else ():
                _say(progress, f'recording {topic.name} [{topic.type_name}]')
            for why in list(session.refused.values())[refused:]:
                _say(progress, f'not recording {why}')
            recorder.flush_if_due()
            if progress is not None and clock() - last_progress >= progress_period:
                last_progress = clock()
                # Over itself on a terminal; one line each where it is a log (a launch, a pipe).
                _say(progress, format_progress(recorder.stats()),
                     end='\r' if progress.isatty() else '\n')
            # Wake for the next flush too: a SIGKILL must not lose more than the flush period.
            wait = max(0.0, min(discovery_period, recorder.flush_due_in()))
            if wait_for_change is None:
                stop.wait(wait)
            else:
                changed = bool(wait_for_change(wait))
    finally:
        session.source.close()
        stats = recorder.close()
    if session.errors:
        raise BagWriteError(session.errors[0], str(recorder.path))
    for name, delay in sorted(session.start_delay.items()):
        _say(progress, f'{name}: recorded from {delay:.3f} s after its publisher was '
                       'discovered, at most')
    _say(progress, format_progress(stats))    # the last line: what the bag holds
    return stats


def _say(out: TextIO | None, line: str, end: str = '\n') -> None:
    if out is not None:
        print(line, end=end, file=out, flush=True)
