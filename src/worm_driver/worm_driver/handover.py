"""
Configs from the bus node's executor thread to its worker thread, and the worker's answer back.

The parameter callback runs in the executor; the core belongs to the worker. The callback hands
a validated config over with :meth:`ConfigHandover.submit` and waits until the worker has applied
it (or refused it: a port that cannot be opened), so the parameter service answers truthfully. A
config the worker has not taken within ``wait`` seconds is withdrawn and refused, never applied
later. The worker calls :meth:`ConfigHandover.take` under the shared condition, then
:meth:`ConfigHandover.apply` on each request. The node's other requests (torque, motor speeds,
re-homing) travel the same way as jobs (:meth:`ConfigHandover.submit_job`): a call the worker
makes on the driver, answered with its result or the driver's reason.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import threading
from typing import Any

from worm_driver.config import BusConfig
from worm_driver.errors import DriverError


__all__ = ['ConfigHandover', 'ConfigRequest', 'JobRequest']


@dataclass
class ConfigRequest:
    """A validated config on its way to the worker, and the worker's answer."""

    config: BusConfig
    done: threading.Event = field(default_factory=threading.Event)
    taken: bool = False
    #: Why it was refused ('' if applied).
    error: str = ''


@dataclass
class JobRequest:
    """A call for the worker to make (on its driver), and its result or why it failed."""

    run: Callable[[], Any]
    done: threading.Event = field(default_factory=threading.Event)
    taken: bool = False
    result: Any = None
    error: str = ''


class ConfigHandover:
    """The queue of configs between the two threads; shares the node's condition variable."""

    def __init__(self, cv: threading.Condition, wait: float = 5.0) -> None:
        self._cv = cv
        self._wait = wait
        self._queue: list[ConfigRequest | JobRequest] = []

    def submit(self, config: BusConfig, accepting: Callable[[], bool]) -> str:
        """
        Executor side: hand ``config`` over and wait; '' if applied, else why not.

        ``accepting`` (called under the condition) says whether the worker still runs.
        """
        return self._submit(ConfigRequest(config), accepting)

    def submit_job(self, run: Callable[[], Any], accepting: Callable[[], bool]
                   ) -> tuple[bool, Any]:
        """Executor side: have the worker call ``run``; (True, its result) or (False, why not)."""
        request = JobRequest(run)
        error = self._submit(request, accepting)
        return (False, error) if error else (True, request.result)

    def _submit(self, request: ConfigRequest | JobRequest, accepting: Callable[[], bool]) -> str:
        with self._cv:
            if not accepting():
                return 'the bus worker is not running'
            self._queue.append(request)
            self._cv.notify_all()
        if request.done.wait(self._wait):
            return request.error
        with self._cv:
            if not request.taken:
                self._queue.remove(request)
                return f'the bus worker was busy for {self._wait:g} s; not applied'
        request.done.wait()  # being applied: bounded by one port open and one bus write
        return request.error

    @property
    def pending(self) -> bool:
        """Whether a config waits for the worker (read under the condition)."""
        return bool(self._queue)

    def take(self) -> list[ConfigRequest | JobRequest]:
        """Worker side, under the condition: every waiting request, marked taken."""
        requests, self._queue = self._queue, []
        for request in requests:
            request.taken = True
        return requests

    @staticmethod
    def apply(request: ConfigRequest | JobRequest,
              reconfigure: Callable[[BusConfig], object]) -> None:
        """Worker side: run ``reconfigure(config)`` or the job and answer; bugs propagate."""
        try:
            if isinstance(request, JobRequest):
                request.result = request.run()
            else:
                reconfigure(request.config)
        except DriverError as err:  # ReconfigureError (joint set, port), a refused request
            request.error = str(err)
        except BaseException as err:
            request.error = f'the bus worker failed: {err}'
            raise
        finally:
            request.done.set()

    def refuse_all(self, reason: str) -> None:
        """Answer every waiting request with ``reason`` (the worker is stopping)."""
        with self._cv:
            requests, self._queue = self._queue, []
        for request in requests:
            request.error = reason
            request.done.set()
