"""Fixtures: virtual LX-16A buses on ptys in a temporary directory, ports and drivers on them."""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
from pathlib import Path
import time

import pytest
import serial

from worm_driver.config import BusConfig
from worm_driver.driver import BusDriver, JointStateSample
from worm_driver.transport import Bus, BusSettings, EchoMode
from worm_driver.virtual import VirtualBus


NAMES = ('joint_1', 'joint_2', 'joint_3', 'joint_4', 'joint_5')


@pytest.fixture
def make_vbus(tmp_path: Path) -> Iterator[Callable[..., VirtualBus]]:
    """Factory of started virtual buses; every one is stopped at teardown."""
    with contextlib.ExitStack() as stack:
        def make(**kwargs: object) -> VirtualBus:
            link = tmp_path / f'bus{len(stack._exit_callbacks)}'
            return stack.enter_context(VirtualBus(link, **kwargs))  # type: ignore[arg-type]
        yield make


@pytest.fixture
def make_bus(
        make_vbus: Callable[..., VirtualBus]) -> Iterator[Callable[..., tuple[Bus, VirtualBus]]]:
    """Factory of (Bus over pyserial, VirtualBus) pairs; ports closed at teardown."""
    ports: list[serial.Serial] = []

    def make(timeout: float = 0.03, retries: int = 1, mode: EchoMode = EchoMode.AUTO,
             **vkw: object) -> tuple[Bus, VirtualBus]:
        vbus = make_vbus(**vkw)
        port = serial.Serial(str(vbus.link), 115200, timeout=timeout)
        ports.append(port)
        return Bus(port, BusSettings(timeout, retries, mode)), vbus
    yield make
    for port in ports:
        port.close()


@pytest.fixture
def rig(make_vbus) -> Iterator[Callable[..., tuple[BusDriver, VirtualBus]]]:
    """Factory of (BusDriver, VirtualBus) pairs (timeout 0.02 s, 1 retry), shut down after."""
    drivers: list[BusDriver] = []

    def make(vbus_kwargs: dict | None = None, **config: object) -> tuple[BusDriver, VirtualBus]:
        vbus = make_vbus(**(vbus_kwargs or {}))
        kwargs = {'port': str(vbus.link), 'timeout': 0.02, 'retries': 1, **config}
        driver = BusDriver(BusConfig(**kwargs))
        drivers.append(driver)
        return driver, vbus
    yield make
    for d in drivers:
        d.shutdown()


def _wait_for(condition: Callable[[], bool], timeout: float = 2.0, poll: float = 0.002) -> bool:
    """Poll ``condition`` until true or ``timeout`` [s]; returns its last value."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return condition()
        time.sleep(poll)
    return True


@pytest.fixture
def wait_for() -> Callable[..., bool]:
    """``wait_for(condition, timeout=2.0)``: poll until true; the last value."""
    return _wait_for


def _complete(sample: JointStateSample | None) -> bool:
    return sample is not None and sample.names == NAMES


def _spin(driver: BusDriver, until: Callable[[JointStateSample | None], bool] = _complete,
          timeout: float = 3.0) -> JointStateSample | None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        sample = driver.update().joint_state
        if until(sample):
            return sample
        time.sleep(0.005)
    raise AssertionError(f'condition not met within {timeout} s; state {driver.state}')


@pytest.fixture
def complete() -> Callable[[JointStateSample | None], bool]:
    """``complete(sample)``: a joint state of all five joints."""
    return _complete


@pytest.fixture
def spin() -> Callable[..., JointStateSample | None]:
    """``spin(driver, until=complete, timeout=3.0)``: update until ``until(sample)``; it."""
    return _spin
