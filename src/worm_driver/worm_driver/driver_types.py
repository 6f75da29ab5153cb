"""Values the bus-node core hands out: its state, joint-state samples, updates; the port opener."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from worm_driver.bus import Transport
from worm_driver.config import DriverConfig
from worm_driver.errors import PortError
from worm_driver.health import Level


__all__ = ['DriverState', 'DriverUpdate', 'JointStateSample', 'open_serial']


class DriverState(str, Enum):
    """What the driver is doing (reported on diagnostics)."""

    DISCONNECTED = 'disconnected'
    IDLE = 'idle'
    ACTIVE = 'active'
    WATCHDOG = 'watchdog'
    SHUTDOWN = 'shutdown'


@dataclass(frozen=True)
class JointStateSample:
    """Joints that answered: stamp [s], positions [rad], velocities [rad/s]."""

    stamp: float
    names: tuple[str, ...]
    positions: tuple[float, ...]
    velocities: tuple[float, ...]


@dataclass(frozen=True)
class DriverUpdate:
    """Result of one :meth:`BusDriver.update`: a joint-state sample if any, and events."""

    joint_state: JointStateSample | None
    telemetry: bool
    events: tuple[tuple[Level, str], ...]


def open_serial(config: DriverConfig) -> Transport:
    """Open ``config.port`` with pyserial; PortError if it cannot be opened."""
    import serial

    try:
        port: Transport = serial.Serial(config.port, config.baud, timeout=config.timeout)
    except (serial.SerialException, OSError, ValueError) as err:
        raise PortError(f'cannot open {config.port}: {err}') from err
    return port
