"""
Scanning a bus for servo IDs: every ID asked ID_READ, an ID without a valid reply asked again.

Verdicts per ID: *present* (a valid reply), *duplicate* (two valid replies to one request: more
than one servo has the ID), *garbled* (something was heard on every attempt but never a valid
reply: two servos colliding on one ID, or a bad line), else silent. One bad or lost reply
never decides: the first round asks every ID once; each further round (up to ``retries``) asks
only the IDs still without a valid reply, an ID that sent bad bytes with the full timeout, a
silent one with the reply time the scan measured (:func:`retry_timeout`), so rounds after the
first cost little. Every ID that answered is then asked once more with a listening window to
count valid replies (:meth:`Bus.collect`): only that finds a duplicate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from worm_driver.errors import BusError, PortError, ServoNotFoundError
from worm_driver.protocol import Command, MAX_ID
from worm_driver.transport import Bus


__all__ = ['SCAN_RETRIES', 'SCAN_TIMEOUT', 'Outcome', 'ScanResult', 'retry_timeout', 'scan']

#: A scan's first-round attempt timeout [s]: an LX-16A answers within ~2 ms of the request
#: through a USB/TTL board, so 0..253 takes ~3 s (an FTDI adapter at its default 16 ms latency
#: timer needs ``timeout=0.03``).
SCAN_TIMEOUT = 0.012
#: Further rounds over the IDs without a valid reply.
SCAN_RETRIES = 2
#: A silent ID asked again waits this many times the slowest reply measured in the scan ...
RETRY_FACTOR = 4.0
#: ... and at least this long [s].
RETRY_FLOOR = 0.004


class Outcome(str, Enum):
    """What one ID_READ attempt to one ID gave."""

    VALID = 'valid'
    BAD = 'bad'  # bytes came, no valid reply: corrupt, incomplete, another ID's frame
    SILENT = 'silent'


@dataclass(frozen=True)
class ScanResult:
    """The verdicts of a scan (IDs in the order asked) and what it cost."""

    present: tuple[int, ...]
    duplicates: tuple[int, ...] = ()
    garbled: tuple[int, ...] = ()
    #: IDs asked more than once (no valid reply in the first round).
    retried: tuple[int, ...] = ()
    #: IDs that answered only when asked again.
    recovered: tuple[int, ...] = ()
    #: Requests sent, the duplicate checks included.
    requests: int = 0

    @property
    def flagged(self) -> tuple[int, ...]:
        """IDs that need a look: duplicates and garbled ones."""
        return self.duplicates + self.garbled


def retry_timeout(timeout: float, replies: Iterable[float]) -> float:
    """The timeout of a silent ID asked again: a few times the slowest reply seen, ≤ timeout."""
    slowest = max(replies, default=None)
    if slowest is None:
        return timeout
    return min(timeout, max(RETRY_FLOOR, RETRY_FACTOR * slowest))


def _ask(bus: Bus, servo_id: int, timeout: float) -> Outcome:
    try:
        bus.transact(servo_id, Command.ID_READ, timeout=timeout, retries=0)
    except PortError:
        raise
    except ServoNotFoundError:
        return Outcome.SILENT
    except BusError:
        return Outcome.BAD
    return Outcome.VALID


def scan(bus: Bus, ids: Iterable[int] = range(MAX_ID + 1), timeout: float = SCAN_TIMEOUT,
         retries: int = SCAN_RETRIES) -> ScanResult:
    """Ask each ID for ID_READ, the ones without a valid reply again; see the module doc."""
    order = list(dict.fromkeys(ids))
    outcomes: dict[int, list[Outcome]] = {sid: [] for sid in order}
    replies: list[float] = []
    requests = 0
    pending = order
    for round_ in range(retries + 1):
        quick = retry_timeout(timeout, replies) if round_ else timeout
        for sid in pending:
            heard = Outcome.BAD in outcomes[sid]
            start = bus.clock()
            outcome = _ask(bus, sid, timeout if heard else quick)
            requests += 1
            if outcome is Outcome.VALID:
                replies.append(bus.clock() - start)
            outcomes[sid].append(outcome)
        pending = [sid for sid in pending if outcomes[sid][-1] is not Outcome.VALID]
        if not pending:
            break
    present = [sid for sid in order if outcomes[sid][-1] is Outcome.VALID]
    duplicates = []
    for sid in present:
        collected = bus.collect(sid, Command.ID_READ, timeout)
        requests += 1
        if sum(f.servo_id == sid for f in collected.frames) > 1:
            duplicates.append(sid)
    return ScanResult(
        present=tuple(present),
        duplicates=tuple(duplicates),
        garbled=tuple(sid for sid in pending if Outcome.BAD in outcomes[sid]),
        retried=tuple(sid for sid in order if len(outcomes[sid]) > 1),
        recovered=tuple(sid for sid in present if len(outcomes[sid]) > 1),
        requests=requests)
