"""The bus node's config handover between its executor and worker threads (no ROS)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
import threading

import pytest

from worm_driver.config import BusConfig
from worm_driver.errors import ReconfigureError
from worm_driver.handover import ConfigHandover


class Worker:
    """A worker thread that applies what it takes with ``apply`` (as the bus node's does)."""

    def __init__(self, handover: ConfigHandover, cv: threading.Condition,
                 apply: Callable[[BusConfig], object]) -> None:
        self.handover, self.cv, self.apply = handover, cv, apply
        self.applied: list[BusConfig] = []
        self.stopping = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while True:
            with self.cv:
                while not self.stopping and not self.handover.pending:
                    self.cv.wait()
                if self.stopping:
                    return
                requests = self.handover.take()
            for request in requests:
                self.handover.apply(request, self._apply)

    def _apply(self, config: BusConfig) -> None:
        self.apply(config)
        self.applied.append(config)

    def stop(self) -> None:
        with self.cv:
            self.stopping = True
            self.cv.notify_all()
        self.thread.join(timeout=5)


@pytest.fixture
def rig() -> Iterator[Callable[..., tuple[ConfigHandover, Worker]]]:
    workers: list[Worker] = []

    def make(apply: Callable[[BusConfig], object] = lambda c: None,
             wait: float = 2.0) -> tuple[ConfigHandover, Worker]:
        cv = threading.Condition()
        handover = ConfigHandover(cv, wait)
        workers.append(Worker(handover, cv, apply))
        return handover, workers[-1]
    yield make
    for w in workers:
        w.stop()


def test_a_config_the_worker_applies_is_accepted_after_it_was_applied(rig):
    handover, worker = rig()
    config = replace(BusConfig(), watchdog_timeout=2.0)
    assert handover.submit(config, lambda: True) == ''
    assert worker.applied == [config]


def test_a_refusal_of_the_core_comes_back_as_the_reason(rig):
    def refuse(config: BusConfig) -> None:
        raise ReconfigureError(f'port {config.port!r} cannot be opened')
    handover, worker = rig(refuse)
    assert handover.submit(BusConfig(port='/dev/nothing'), lambda: True) == (
        "port '/dev/nothing' cannot be opened")
    assert worker.applied == []


def test_a_config_not_taken_in_time_is_withdrawn_and_never_applied(rig):
    handover, worker = rig(wait=0.05)
    with worker.cv:  # the worker is busy: it cannot take anything while this is held
        assert 'busy for 0.05 s' in handover.submit(BusConfig(), lambda: True)
        assert not handover.pending
    assert handover.submit(BusConfig(retries=1), lambda: True) == ''
    assert worker.applied == [BusConfig(retries=1)]


def test_nothing_is_queued_for_a_stopped_worker_and_waiting_ones_are_answered(rig, wait_for):
    handover, worker = rig()
    assert handover.submit(BusConfig(), lambda: False) == 'the bus worker is not running'
    worker.stop()  # it stops between a submit's check and its queueing: nobody takes the config
    answers: list[str] = []
    waiting = threading.Thread(target=lambda: answers.append(
        handover.submit(BusConfig(), lambda: True)))
    waiting.start()
    assert wait_for(lambda: handover.pending)
    handover.refuse_all('the bus node is shutting down')
    waiting.join(timeout=5)
    assert answers == ['the bus node is shutting down'] and worker.applied == []
