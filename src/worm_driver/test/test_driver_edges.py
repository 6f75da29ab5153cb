"""The bus core at its edges: a lost port's diagnostics, an unreachable port's log, shutdown."""

from __future__ import annotations

from dataclasses import replace
import logging

import serial

from worm_driver.config import BusConfig
from worm_driver.driver import BusDriver, DriverState
from worm_driver.errors import PortError
from worm_driver.health import Level
from worm_driver.worker import BusWorker

from .test_worker import LOGGER, Recorder


def test_every_servo_is_stale_in_the_first_diagnostics_after_the_port_is_lost(rig, spin):
    driver, vbus = rig()
    spin(driver)
    assert all(h.level is Level.OK for h in driver.diagnostics()[1:])
    vbus.unplug()
    events = ()
    for _ in range(50):
        update = driver.update()
        events += update.events
        if driver.state is DriverState.DISCONNECTED:
            break
    assert any(level is Level.ERROR and 'port lost' in msg for level, msg in events)
    bus, *servos = driver.diagnostics()
    assert bus.level is Level.ERROR and len(servos) == 5
    assert all(h.level is Level.STALE and h.message.startswith('port lost') for h in servos)


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_an_unreachable_port_is_logged_at_once_then_every_ten_seconds(caplog):
    caplog.set_level(logging.INFO, logger='worm_driver.edges')

    def refuse(config: BusConfig) -> serial.Serial:
        raise PortError(f'cannot open {config.port}: [Errno 2] No such file or directory')
    clock = Clock()
    driver = BusDriver(BusConfig(port='/dev/ttyUSB9'), open_port=refuse, clock=clock,
                       logger=logging.getLogger('worm_driver.edges'))
    first = driver.update()
    errors = [r for r in caplog.records if r.levelno == logging.ERROR]
    assert len(errors) == 1 and first.events and first.events[0][0] is Level.ERROR
    assert 'port /dev/ttyUSB9 unavailable: cannot open /dev/ttyUSB9: [Errno 2]' in \
        errors[0].getMessage()
    while clock.now < 25.0:
        clock.now += 0.02
        driver.update()
    errors = [r.getMessage() for r in caplog.records if r.levelno == logging.ERROR]
    assert len(errors) == 3 and all('still unavailable' in m for m in errors[1:]), errors


class FailingPort:
    """A serial port whose every call fails once ``broken()`` is true (the bus went first)."""

    def __init__(self, port: serial.Serial, broken) -> None:
        self._port, self._broken = port, broken

    def __getattr__(self, name: str):
        return getattr(self._port, name)

    def _check(self) -> None:
        if self._broken():
            raise OSError(5, 'Input/output error')

    def write(self, data: bytes) -> int | None:
        self._check()
        return self._port.write(data)

    def read(self, size: int = 1) -> bytes:
        self._check()
        return self._port.read(size)

    def reset_input_buffer(self) -> None:
        self._check()
        self._port.reset_input_buffer()


def test_a_port_lost_at_shutdown_is_no_error_and_the_line_says_hold_not_sent(make_vbus, caplog,
                                                                             wait_for):
    caplog.set_level(logging.INFO, logger=LOGGER)
    vbus = make_vbus()
    recorder = Recorder()
    config = BusConfig(port=str(vbus.link), timeout=0.02, retries=1)

    def open_port(c: BusConfig) -> FailingPort:
        return FailingPort(serial.Serial(c.port, c.baud, timeout=c.timeout),
                           lambda: not recorder.open)
    driver = BusDriver(config, open_port=open_port)
    worker = BusWorker(driver, recorder, logging.getLogger(LOGGER), reconfigure_wait=2.0)
    worker.start()
    assert wait_for(lambda: len(recorder.joint_states) > 3)
    recorder.open = False  # the context closed (SIGINT) and, at once, the port failed
    assert wait_for(lambda: 'port lost' in caplog.text)
    assert worker.stop() is None
    assert not [r for r in caplog.records if r.levelno >= logging.ERROR], caplog.text
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any(m.startswith('bus: port lost while shutting down') for m in warnings)
    assert warnings[-1].startswith('bus shut down: port lost (') and \
        warnings[-1].endswith('on_shutdown hold not sent')


def test_a_shutdown_whose_write_fails_reports_it_was_not_sent(make_vbus, caplog):
    caplog.set_level(logging.INFO, logger='worm_driver.edges')
    vbus = make_vbus()
    broken = False
    config = BusConfig(port=str(vbus.link), timeout=0.02, retries=1, on_shutdown='unload')
    driver = BusDriver(
        config, logger=logging.getLogger('worm_driver.edges'),
        open_port=lambda c: FailingPort(serial.Serial(c.port, c.baud, timeout=c.timeout),
                                        lambda: broken))
    driver.update()
    assert driver.bus is not None
    broken = True
    report = driver.shutdown()
    assert not report.sent and 'Input/output error' in report.error
    assert report.line() == (False, f'bus shut down: port lost ({report.error}); on_shutdown '
                                    'unload not sent')
    assert not [r for r in caplog.records if r.levelno >= logging.ERROR]
    assert driver.shutdown() is report


def test_a_shutdown_names_the_servos_that_did_not_confirm_it(rig, spin):
    driver, vbus = rig(on_shutdown='unload')
    spin(driver)
    vbus.faults = replace(vbus.faults, missing={3})
    report = driver.shutdown()
    assert report.sent and report.confirmed == (1, 2, 4, 5) and report.unconfirmed == (3,)
    assert report.line() == (False, 'bus shut down: on_shutdown unload sent to every servo, '
                                    'but servo(s) 3 never read back unloaded')
