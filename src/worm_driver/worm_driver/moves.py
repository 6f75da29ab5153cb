"""
The frames of one joint command, without I/O: a preset for every joint and one start.

Joints named in the command go to their target; a joint left out keeps the target it was last
sent, unless that was forgotten (after a watchdog hold or unload, a safety unload, a reconnect):
then it holds its *measured* position. A first move after idle runs no faster than
``first_move_speed``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import math

from worm_description.robot import RAD_PER_UNIT, ServoSpec
from worm_driver.config import BusConfig
from worm_driver.health import ServoStatus
from worm_driver.protocol import BROADCAST_ID, Command


__all__ = ['MovePlan', 'first_move_ms', 'plan_moves']

_SPEC = ServoSpec()
#: Frames for ``Bus.write_many``: (servo ID, command, values).
Batch = list[tuple[int, Command, tuple[int, ...]]]


@dataclass(frozen=True)
class MovePlan:
    """The frames to send, the servos they start and the target each of them now holds."""

    batch: Batch
    started: tuple[int, ...]
    targets: dict[int, int]


def plan_moves(ids: Sequence[int], targets: Mapping[int, int], held: Mapping[int, int],
               status: Mapping[int, ServoStatus], load_sent: Mapping[int, bool],
               time_ms: int) -> MovePlan:
    """
    Presets of every joint (``targets``, else ``held``, else measured) and their MOVE_START.

    A servo made safe or never read (no target, no position) is left out; then each started
    servo gets its own MOVE_START, since a broadcast would also run the left-out one's preset.
    LOAD goes first to each servo whose ``load_sent`` is false.
    """
    batch: Batch = []
    started: list[int] = []
    kept: dict[int, int] = {}
    for sid in ids:
        units = targets.get(sid, held.get(sid, status[sid].position))
        if status[sid].safe or units is None:
            continue
        kept[sid] = units
        if not load_sent[sid]:
            batch.append((sid, Command.LOAD_OR_UNLOAD_WRITE, (1,)))
        batch.append((sid, Command.MOVE_TIME_WAIT_WRITE, (min(max(units, 0), 1000), time_ms)))
        started.append(sid)
    if len(started) == len(ids):
        batch.append((BROADCAST_ID, Command.MOVE_START, ()))
    else:
        batch += [(sid, Command.MOVE_START, ()) for sid in started]
    return MovePlan(batch, tuple(started), kept)


def first_move_ms(config: BusConfig, targets: Mapping[int, int],
                  positions: Mapping[int, int | None]) -> int:
    """
    Move time [ms] of a first move: ``move_time_ms`` or longer, as the speed limit needs.

    No joint moves faster than ``first_move_speed`` from where it measures (an unknown position
    counts as 1000 units away).
    """
    speed = config.first_move_speed / RAD_PER_UNIT  # units/s
    far = max((abs(t - p) if (p := positions.get(sid)) is not None else 1000
               for sid, t in targets.items()), default=0)
    limited = math.ceil(far / speed * 1000.0)
    return min(max(config.move_time_ms, limited), _SPEC.move_time_max_ms)
