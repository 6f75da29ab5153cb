"""
Faults of the virtual bus, parsed from a spec and switchable at run time.

Spec: comma-separated ``name=value`` items, for example
``drop=0.2,corrupt=0.1,delay=0.03,missing=3,duplicate=2,stall=5+4,seed=7``:

- ``drop=P`` — each reply is lost with probability P;
- ``corrupt=P`` — one byte of each reply is flipped with probability P;
- ``delay=S`` — every reply comes S seconds late;
- ``limp=R`` — an unloaded shaft falls at R units/s towards mid-range (500: gravity on a limp
  joint);
- ``missing=IDS`` — those servos are absent (IDs joined by ``+``);
- ``duplicate=IDS`` — a second servo answers on each of those IDs: replies collide;
- ``stall=IDS`` — those servos are stalled (locked rotor: no motion, heating);
- ``silent=CMDS`` — no servo answers those read commands (numbers joined by ``+``; ``silent=8``:
  a clone that leaves MOVE_TIME_WAIT_READ unanswered);
- ``seed=N`` — seed of the fault random generator (default 0, so runs repeat).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import random

from worm_driver.errors import EmulatorError


__all__ = ['Faults', 'collide', 'parse_faults']


@dataclass
class Faults:
    """Fault settings; mutate them at run time (the server reads them on every reply)."""

    drop: float = 0.0
    corrupt: float = 0.0
    delay: float = 0.0
    limp: float = 0.0
    missing: set[int] = field(default_factory=set)
    duplicate: set[int] = field(default_factory=set)
    stall: set[int] = field(default_factory=set)
    silent: set[int] = field(default_factory=set)
    seed: int = 0
    rng: random.Random = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ('drop', 'corrupt'):
            p = getattr(self, name)
            if not 0.0 <= p <= 1.0:
                raise EmulatorError(f'fault {name}={p} is not a probability in 0..1')
        if not 0.0 <= self.delay <= 10.0:
            raise EmulatorError(f'fault delay={self.delay} s is outside 0..10 s')
        if not 0.0 <= self.limp <= 10000.0:
            raise EmulatorError(f'fault limp={self.limp} units/s is outside 0..10000')
        self.rng = random.Random(self.seed)

    def mangle(self, reply: bytes) -> bytes | None:
        """Apply drop and corrupt to one reply frame: None if dropped."""
        if self.drop and self.rng.random() < self.drop:
            return None
        if self.corrupt and self.rng.random() < self.corrupt:
            data = bytearray(reply)
            i = self.rng.randrange(2, len(data))
            data[i] ^= 1 << self.rng.randrange(8)
            return bytes(data)
        return reply


def collide(a: bytes, b: bytes) -> bytes:
    """Two servos answering at once: line low wins, the second reply 3 bits late."""
    n = max(len(a), len(b))
    a = a.ljust(n, b'\xff')
    b = b.ljust(n, b'\xff')
    late = bytes(((b[i] << 3) | ((b[i - 1] >> 5) if i else 0x07)) & 0xFF for i in range(n))
    return bytes(x & y for x, y in zip(a, late, strict=True))


def _ids(name: str, value: str) -> set[int]:
    try:
        ids = {int(v) for v in value.split('+') if v}
    except ValueError:
        raise EmulatorError(f'fault {name}={value!r}: IDs must be integers joined by +') from None
    bad = [i for i in ids if not 0 <= i <= 253]
    if bad:
        raise EmulatorError(f'fault {name}={value!r}: IDs {bad} outside 0..253')
    return ids


def parse_faults(spec: str) -> Faults:
    """Faults from a spec such as ``drop=0.1,missing=3``; EmulatorError names a bad item."""
    kwargs: dict[str, object] = {}
    for item in filter(None, (s.strip() for s in spec.split(','))):
        name, sep, value = item.partition('=')
        if not sep:
            raise EmulatorError(f'fault item {item!r} is not name=value')
        if name in ('drop', 'corrupt', 'delay', 'limp'):
            try:
                kwargs[name] = float(value)
            except ValueError:
                raise EmulatorError(f'fault {name}={value!r} is not a number') from None
        elif name in ('missing', 'duplicate', 'stall', 'silent'):
            kwargs[name] = _ids(name, value)
        elif name == 'seed':
            try:
                kwargs['seed'] = int(value)
            except ValueError:
                raise EmulatorError(f'fault seed={value!r} is not an integer') from None
        else:
            raise EmulatorError(
                f'unknown fault {name!r}; known: drop, corrupt, delay, limp, missing, '
                'duplicate, stall, silent, seed')
    return Faults(**kwargs)  # type: ignore[arg-type]
