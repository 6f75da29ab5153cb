"""
The process-wide context: init/shutdown state, global arguments, participant, signals.

One DDS participant per process, as rmw_cyclonedds has, and signal handling as rclpy does it.

rclpy's signal handlers, which this mirrors: SIGINT and SIGTERM shut every context down and wake
every executor; SIGINT then raises KeyboardInterrupt as Python's default handler does, SIGTERM
makes ``spin`` raise ExternalShutdownException. A C-level DDS wait cannot run Python handlers, so
the signal's wakeup byte is read by a small thread that wakes the executors' wait sets.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import logging
import os
import signal
import socket
import sys
import threading
import time
from typing import Any

from cyclonedds.core import GuardCondition
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.qos import Policy, Qos
from cyclonedds.topic import Topic

from worm_common.startup import startup_guarded
from worm_dds import logging as dds_logging
from worm_dds.config import cyclone_config, discovery_options, domain_id_from_env
from worm_dds.errors import RuntimeBackendError
from worm_dds.graph import Graph
from worm_dds.rosargs import parse_ros_args, RosArgs


__all__ = ['Context', 'get_default_context', 'signal_received']

_log = logging.getLogger('worm_dds')
#: Longest sleep of ``wait_for`` between two looks at its condition [s]: a safety net only,
#: every change it waits for (discovery, matching, shutdown, signals) wakes it at once.
_RECHECK = 5.0




class Context:
    """Initialisation state, global arguments and the DDS participant of this process."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._initialized = False
        self._shutdown = False
        self._callbacks: list[Callable[[], None]] = []
        self._wakers: list[GuardCondition] = []
        self._raised: dict[int, Callable[[], None]] = {}
        self.ros_args: RosArgs = parse_ros_args([])[0]
        self.domain_id = 0
        self._domain: Domain | None = None
        self._participant: tuple[DomainParticipant, Graph] | None = None
        self._topics: dict[str, Topic[Any]] = {}

    def init(self, args: list[str] | None = None, *, domain_id: int | None = None) -> None:
        """Parse the global ``--ros-args`` of ``args`` (default ``sys.argv``) and initialise."""
        with self._lock:
            if self._initialized and not self._shutdown:
                raise RuntimeError('Context.init() must only be called once')
            argv = list(sys.argv if args is None else args)
            self.ros_args = parse_ros_args(argv[1:] if argv else [])[0]
            self.domain_id = domain_id_from_env() if domain_id is None else int(domain_id)
            dds_logging.configure(dict(self.ros_args.log_levels))
            self._initialized = True
            self._shutdown = False

    def ok(self) -> bool:
        """True between init() and shutdown()."""
        return self._initialized and not self._shutdown

    def shutdown(self) -> None:
        """Shut down: run the shutdown callbacks, wake every executor."""
        with self._lock:
            if not self.ok():
                raise RuntimeError('failed to shutdown: rcl_shutdown already called on the '
                                   'given context')
            self._shutdown = True
            callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback()
        self.wake_all()

    def try_shutdown(self) -> None:
        """Shut down if not already shut down."""
        with self._lock:
            if self.ok():
                self.shutdown()

    def on_shutdown(self, callback: Callable[[], None]) -> None:
        """Call ``callback`` when the context shuts down."""
        with self._lock:
            self._callbacks.append(callback)

    @property
    def participant(self) -> DomainParticipant:
        """The process's participant, created on first use."""
        return self._made()[0]

    @property
    def graph(self) -> Graph:
        """The ROS graph over the participant's discovery, made with the participant."""
        return self._made()[1]

    def _made(self) -> tuple[DomainParticipant, Graph]:
        with self._lock:
            if self._participant is None:
                self._participant = self._create_participant()
            return self._participant

    def _create_participant(self) -> tuple[DomainParticipant, Graph]:
        config = cyclone_config(discovery_options())
        _log.debug('Cyclone DDS config for domain %d: %s', self.domain_id, config)
        try:
            self._domain = Domain(self.domain_id, config) if config else None
            participant = DomainParticipant(
                self.domain_id, qos=Qos(Policy.Userdata(b'enclave=/;')))
        except Exception as err:  # cyclonedds raises DDSException with a code only
            raise RuntimeBackendError(
                f'cannot create a DDS participant in domain {self.domain_id}: {err}; '
                f'config: {config or "(Cyclone defaults)"}') from err
        return participant, Graph(participant)

    def topic(self, fq_name: str, msg_type: type[Any]) -> Topic[Any]:
        """The DDS topic ``rt<fq_name>`` of ``msg_type``, created once per process."""
        with self._lock:
            key = f'{fq_name}|{msg_type.__idl_typename__}'
            if key not in self._topics:
                self._topics[key] = Topic(self.participant, 'rt' + fq_name, msg_type)
            return self._topics[key]

    def new_waker(self, raised: Callable[[], None] | None = None) -> GuardCondition:
        """
        A guard condition that shutdown and signals trigger, for an executor's wait set.

        ``raised`` is called right after each time the context raises the guard, so that the
        owner knows to reset it.
        """
        guard = GuardCondition(self.participant)
        with self._lock:
            self._wakers.append(guard)
            if raised is not None:
                self._raised[id(guard)] = raised
        return guard

    def drop_waker(self, guard: GuardCondition) -> None:
        """Forget a waker of ``new_waker`` (a wait that is over)."""
        with self._lock:
            if guard in self._wakers:
                self._wakers.remove(guard)
            self._raised.pop(id(guard), None)

    def wake_all(self) -> None:
        """Trigger every waker."""
        with self._lock:
            wakers = [(g, self._raised.get(id(g))) for g in self._wakers]
        for guard, raised in wakers:
            guard.set(True)
            if raised is not None:
                raised()

    def wait_for(self, ready: Callable[[], bool], timeout_sec: float | None = None,
                 entities: Sequence[Any] = ()) -> bool:
        """
        Sleep until ``ready()`` is true (True), the timeout passes or shutdown (False).

        Event-driven, for the waits of command-line tools: it wakes when discovery changes,
        when one of ``entities`` (readers, writers) is matched or unmatched, and on shutdown
        or a signal, and looks at ``ready()`` then (and every few seconds as a safety net).
        """
        from worm_dds.waiting import GraphWaiter
        end = None if timeout_sec is None else time.monotonic() + timeout_sec
        waiter = GraphWaiter(self, entities)
        try:
            while True:
                if ready():
                    return True
                left = _RECHECK if end is None else min(_RECHECK, end - time.monotonic())
                if not self.ok() or left <= 0:
                    return False
                waiter.wait(left)
        finally:
            waiter.close()


_default = Context()


def signal_received() -> int | None:
    """The SIGINT or SIGTERM that shut this process's context down, if one did."""
    return signal_bridge.received


def get_default_context() -> Context:
    """The default (global) context."""
    return _default


class _SignalBridge:
    """Installs rclpy-like SIGINT/SIGTERM handlers and wakes executors when a signal arrives."""

    def __init__(self) -> None:
        self.installed = False
        self.received: int | None = None
        self._previous: dict[int, Any] = {}
        self._old_fd = -1

    def install(self) -> None:
        if self.installed or threading.current_thread() is not threading.main_thread():
            return
        self.received = None
        reader, writer = socket.socketpair()
        reader.setblocking(True)
        writer.setblocking(False)
        self._sockets = (reader, writer)
        self._old_fd = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handle)
        if self._previous[signal.SIGINT] == signal.SIG_DFL and startup_guarded():
            # SIGINT was left at its default only for the start-up (worm_common.startup):
            # from now on it raises KeyboardInterrupt, as Python's own handler does.
            self._previous[signal.SIGINT] = signal.default_int_handler
        threading.Thread(target=self._pump, args=(reader,), daemon=True,
                         name='worm-signal-wakeup').start()
        self.installed = True

    def uninstall(self) -> None:
        if not self.installed or threading.current_thread() is not threading.main_thread():
            return
        for sig, previous in self._previous.items():
            if signal.getsignal(sig) == self._handle:   # not one set after ours (SIG_IGN)
                signal.signal(sig, previous)
        signal.set_wakeup_fd(self._old_fd)
        self._sockets[1].close()
        self.installed = False

    @staticmethod
    def _pump(reader: socket.socket) -> None:
        while True:
            try:
                if not reader.recv(64):
                    return
            except OSError:
                return
            _default.wake_all()

    def _handle(self, signum: int, frame: Any) -> None:
        if self.received is not None:   # already stopping: one more changes nothing
            return
        self.received = signum
        _default.try_shutdown()
        previous = self._previous.get(signum)
        if signum == signal.SIGINT and callable(previous):
            previous(signum, frame)


signal_bridge = _SignalBridge()


def pid() -> int:
    """This process's id (for names that must be unique per process)."""
    return os.getpid()
