"""The bus node's worker thread on the virtual bus: commands, configs, outputs, shutdown."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
import logging
import threading

import pytest

from worm_driver.driver import DriverState, JointStateSample
from worm_driver.health import Health, HealthLimits, ServoStatus
from worm_driver.mapping import JointMapping
from worm_driver.virtual import VirtualBus
from worm_driver.worker import BusWorker, QUEUE_DEPTH, rate_of


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')
LOGGER = 'worm_driver.test_worker'


class Recorder:
    """The node's side of the worker: records what it is handed (on the worker thread)."""

    def __init__(self) -> None:
        self.joint_states: list[JointStateSample] = []
        self.servo_states = 0
        self.diagnostics: list[tuple[str, dict[str, str]]] = []
        self.refused: list[str] = []
        self.open = True
        self.fail: Exception | None = None
        self.failed = threading.Event()

    def publish_joint_state(self, sample: JointStateSample) -> None:
        if self.fail is not None:
            raise self.fail
        self.joint_states.append(sample)

    def publish_servo_states(self, statuses: tuple[ServoStatus, ...], mapping: JointMapping,
                             limits: HealthLimits) -> None:
        assert tuple(s.servo_id for s in statuses) == mapping.ids == (1, 2, 3, 4, 5)
        self.servo_states += 1

    def publish_diagnostics(self, healths: Sequence[Health], port: str, ids: Sequence[int],
                            values: dict[str, str]) -> None:
        assert len(healths) == len(ids) + 1
        self.diagnostics.append((healths[0].message, values))

    def refuse(self, reason: str) -> None:
        self.refused.append(reason)

    def publishing(self) -> bool:
        return self.open

    def worker_failed(self) -> None:
        self.failed.set()


Make = Callable[..., tuple[BusWorker, Recorder, VirtualBus]]


@pytest.fixture
def make_worker(rig) -> Iterator[Make]:
    """Factory of (worker, recorder, virtual bus); ``start=False`` leaves the thread unstarted."""
    workers: list[BusWorker] = []

    def make(start: bool = True, **config: object) -> tuple[BusWorker, Recorder, VirtualBus]:
        driver, vbus = rig(**config)
        recorder = Recorder()
        worker = BusWorker(driver, recorder, logging.getLogger(LOGGER), reconfigure_wait=2.0)
        workers.append(worker)
        if start:
            worker.start()
        return worker, recorder, vbus
    yield make
    for worker in workers:
        if worker._thread.ident is not None:
            worker.stop(timeout=5.0)


def _complete(recorder: Recorder) -> bool:
    return any(s.names == NAMES for s in recorder.joint_states)


def test_commands_reach_the_bus_and_reads_servo_states_and_diagnostics_are_handed_over(
        make_worker, wait_for):
    worker, recorder, vbus = make_worker()
    assert wait_for(lambda: _complete(recorder) and recorder.servo_states and recorder.diagnostics)
    worker.put(NAMES, [0.1] * 5)
    target = worker.driver.mapping.to_units('joint_1', 0.1)
    assert wait_for(lambda: vbus.servo(1).preset[0] == target)
    assert list(recorder.diagnostics[0][1]) == ['on_timeout', 'on_shutdown', 'read_rate_hz',
                                                'refused_commands', 'dropped_commands']
    assert wait_for(lambda: len(recorder.joint_states) >= 10)
    assert float(worker.values()['read_rate_hz']) > 0.0


def test_a_full_queue_drops_the_oldest_commands_and_counts_them(make_worker, wait_for):
    worker, recorder, vbus = make_worker(start=False)
    worker.driver.update()  # connects (the thread does not run yet)
    for i in range(QUEUE_DEPTH + 2):
        worker.put(['joint_1'], [0.01 * i])
    assert worker.dropped == 2 and worker.values()['dropped_commands'] == '2'
    worker.start()
    target = worker.driver.mapping.to_units('joint_1', 0.01 * (QUEUE_DEPTH + 1))
    assert wait_for(lambda: vbus.servo(1).preset[0] == target)  # the newest was sent


def test_refused_commands_are_counted_and_handed_to_the_node(make_worker, wait_for):
    worker, recorder, vbus = make_worker()
    worker.put(['elbow'], [0.0])
    worker.put(['joint_2'], [float('nan')])
    assert wait_for(lambda: len(recorder.refused) == 2)
    assert "unknown joint 'elbow'" in recorder.refused[0]
    assert 'joint_2: position nan is not a finite number' in recorder.refused[1]
    assert worker.refused == 2
    assert wait_for(lambda: recorder.diagnostics[-1][1]['refused_commands'] == '2', timeout=3.0)


def test_a_config_is_answered_once_the_driver_applied_or_refused_it(make_worker, tmp_path):
    worker, _, _ = make_worker()
    config = worker.driver.config
    assert worker.reconfigure(replace(config, watchdog_timeout=2.0)) == ''
    assert worker.driver.config.watchdog_timeout == 2.0
    absent = str(tmp_path / 'absent')
    assert 'cannot be opened' in worker.reconfigure(replace(config, port=absent))
    assert worker.driver.config.port == config.port


@pytest.mark.parametrize(('action', 'loaded'), [('hold', True), ('unload', False)])
def test_stop_applies_on_shutdown_last_and_says_so(make_worker, wait_for, caplog, action,
                                                   loaded):
    caplog.set_level(logging.INFO, logger=LOGGER)
    worker, recorder, vbus = make_worker(on_shutdown=action)
    assert wait_for(lambda: _complete(recorder))
    worker.put(NAMES, [0.1] * 5)
    assert wait_for(lambda: all(s.loaded for s in vbus.servos))
    assert worker.stop() is None
    assert worker.driver.state is DriverState.SHUTDOWN
    what = 'answered after it' if action == 'hold' else 'read back unloaded'
    assert f'bus shut down: on_shutdown {action} sent to every servo; all 5 {what}' \
        in caplog.messages
    assert wait_for(lambda: all(s.loaded is loaded for s in vbus.servos))
    assert worker.reconfigure(worker.driver.config) == 'the bus worker is not running'


def test_stop_without_a_port_says_on_shutdown_was_not_applied(make_worker, wait_for, caplog,
                                                              tmp_path):
    caplog.set_level(logging.INFO, logger=LOGGER)
    worker, recorder, _ = make_worker(port=str(tmp_path / 'absent'))
    assert wait_for(lambda: recorder.diagnostics)
    assert 'unavailable' in recorder.diagnostics[0][0]
    assert worker.stop() is None
    assert ('bus shut down while the port was unavailable: on_shutdown not applied'
            in caplog.messages)


def test_an_unexpected_error_ends_the_worker_after_on_shutdown(make_worker, wait_for, caplog):
    caplog.set_level(logging.INFO, logger=LOGGER)
    worker, recorder, vbus = make_worker(start=False, on_shutdown='unload')
    worker.driver.update()
    worker.put(NAMES, [0.1] * 5)  # sent in the first pass, which then fails
    recorder.fail = RuntimeError('a bug in the node')
    worker.start()
    assert recorder.failed.wait(timeout=5.0)
    assert worker.driver.state is DriverState.SHUTDOWN
    assert wait_for(lambda: vbus.servo(1).last_start is not None
                    and not any(s.loaded for s in vbus.servos))
    fatal = [r for r in caplog.records if r.levelno == logging.CRITICAL]
    assert len(fatal) == 1 and 'bus worker failed; shutting down' in fatal[0].getMessage()
    assert 'a bug in the node' in fatal[0].getMessage()
    assert worker.stop() is recorder.fail


def test_a_publish_that_fails_once_the_context_closed_ends_the_worker_quietly(make_worker,
                                                                             wait_for,
                                                                             caplog):
    caplog.set_level(logging.INFO, logger=LOGGER)
    worker, recorder, _ = make_worker(start=False)
    recorder.open = False
    recorder.fail = RuntimeError('context is not valid')
    worker.start()
    assert wait_for(lambda: not worker._thread.is_alive())
    assert worker.driver.state is DriverState.SHUTDOWN and not recorder.failed.is_set()
    assert worker.stop() is None
    assert 'bus shut down: on_shutdown hold sent to every servo; all 5 answered after it' \
        in caplog.messages


def test_the_read_rate_counts_the_stamps_of_the_last_span():
    assert rate_of([0.0, 0.1, 0.2, 0.3], now=0.3) == pytest.approx(10.0)
    assert rate_of([0.0, 5.0, 5.1, 5.2], now=5.2, span=2.0) == pytest.approx(10.0)
    assert rate_of([5.0, 5.1], now=5.1) == 0.0
    assert rate_of([], now=1.0) == 0.0
