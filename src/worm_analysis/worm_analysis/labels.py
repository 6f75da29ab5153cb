"""
What the two compared streams are called in a report, in the user's words.

- One bag with the default topics (``/worm/joint_states`` against ``/worm/twin/joint_states``):
  ``hardware`` and ``twin``.
- One bag with other topics: the topic names.
- Two bags: each run by its bag's folder name (with as many parent folders as tell them apart,
  or ``(1)``/``(2)`` for the same folder twice).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path


__all__ = ['DEFAULT_HARDWARE', 'DEFAULT_TWIN', 'HARDWARE', 'ROLE', 'RUN', 'Stream', 'TOPIC',
           'TWIN', 'lag_sentence', 'run_names', 'streams_of']

HARDWARE, TWIN = 'hardware', 'twin'
DEFAULT_HARDWARE = '/worm/joint_states'
DEFAULT_TWIN = '/worm/twin/joint_states'
#: How a stream got its label: a role word, its topic name, or its run (bag folder).
ROLE, TOPIC, RUN = 'role', 'topic', 'run'


@dataclass(frozen=True)
class Stream:
    """One side of the joint comparison: its label, topic and bag."""

    label: str
    topic: str
    bag: str
    kind: str

    @property
    def name(self) -> str:
        """For titles and legends: ``hardware``, ``/hw/joint_states`` or ``run day1``."""
        return f'run {self.label}' if self.kind == RUN else self.label

    @property
    def noun(self) -> str:
        """In a sentence: ``the hardware``, ``/hw/joint_states`` or ``run day1``."""
        return f'the {self.label}' if self.kind == ROLE else self.name

    @property
    def markdown(self) -> str:
        """In Markdown: topic names as code."""
        return f'`{self.label}`' if self.kind == TOPIC else self.name


def run_names(bags: tuple[str, ...]) -> tuple[str, ...]:
    """Each bag's folder name, with parent folders added until they differ."""
    parts = [Path(b).resolve().parts for b in bags]
    longest = max(len(p) for p in parts)
    for depth in range(1, longest + 1):
        names = tuple('/'.join(p[-depth:]) for p in parts)
        if len(set(names)) == len(names):
            return names
    base = tuple(Path(b).resolve().name or str(b) for b in bags)
    return tuple(f'{n} ({k + 1})' for k, n in enumerate(base))


def streams_of(topic_a: str, topic_b: str, bag_a: str,
               bag_b: str | None) -> tuple[Stream, Stream]:
    """The reference stream (errors are measured from it) and the compared one."""
    if bag_b is not None:
        one, two = run_names((bag_a, bag_b))
        return Stream(one, topic_a, bag_a, RUN), Stream(two, topic_b, bag_b, RUN)
    if (topic_a, topic_b) == (DEFAULT_HARDWARE, DEFAULT_TWIN):
        return (Stream(HARDWARE, topic_a, bag_a, ROLE), Stream(TWIN, topic_b, bag_a, ROLE))
    return Stream(topic_a, topic_a, bag_a, TOPIC), Stream(topic_b, topic_b, bag_a, TOPIC)


def lag_sentence(lag: float, ref: Stream, other: Stream) -> str:
    """``lag`` [s] in words: τ > 0 means ``ref(t) ≈ other(t − τ)``, ``ref`` later."""
    if not math.isfinite(lag):
        return f'the lag of {ref.noun} behind {other.noun} is unknown'
    ms = abs(lag) * 1e3
    if round(ms, 1) == 0:
        return f'{ref.noun} and {other.noun} are in step (lag 0.0 ms)'
    verb = 'lags' if lag > 0 else 'leads'
    return f'{ref.noun} {verb} {other.noun} by {ms:.1f} ms'
