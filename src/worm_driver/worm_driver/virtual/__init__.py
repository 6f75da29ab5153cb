"""The virtual LX-16A bus: servo models behind a pseudo-terminal, with faults on demand."""

from worm_driver.virtual.faults import Faults, parse_faults
from worm_driver.virtual.model import VirtualServo
from worm_driver.virtual.server import VirtualBus


__all__ = ['Faults', 'VirtualBus', 'VirtualServo', 'parse_faults']
