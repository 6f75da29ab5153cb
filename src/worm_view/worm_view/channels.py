"""
Which of the wanted topics to serve now, and with which subscription QoS (pure: no ROS).

A topic is served once it has a publisher and a type the type store knows, each topic once.
The subscription is reliable only if every publisher offers reliable, transient local only if
every one offers it (so it matches them all, as ``ros2 bag record`` chooses), and shallow: the
server queues per client, the DDS reader need not.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass


__all__ = ['Offered', 'TopicPlan', 'plan_topics']


@dataclass(frozen=True)
class Offered:
    """A publisher's offered QoS, as far as matching goes."""

    reliable: bool
    transient_local: bool


@dataclass(frozen=True)
class TopicPlan:
    """A topic to subscribe to: its type and the subscription's QoS."""

    topic: str
    type_name: str
    reliable: bool
    transient_local: bool


def plan_topics(wanted: Iterable[str], served: Collection[str],
                graph: Mapping[str, Sequence[str]],
                publishers: Callable[[str], Sequence[Offered]],
                known: Callable[[str], bool]) -> tuple[list[TopicPlan], list[str]]:
    """
    The wanted topics to serve now, and the reasons for those that cannot be served.

    ``graph`` is the graph's topic → types, ``publishers(topic)`` the offered QoS of its
    publishers (looked at only for wanted topics that are in the graph and not yet served).
    """
    plans: list[TopicPlan] = []
    reasons: list[str] = []
    for topic in wanted:
        types = graph.get(topic)
        if topic in served or not types:
            continue
        offered = publishers(topic)
        if not offered:
            continue
        type_name = types[0]
        if len(set(types)) > 1:
            reasons.append(f'{topic} carries several types ({", ".join(types)}): not served')
            continue
        if not known(type_name):
            reasons.append(f'{topic}: type {type_name} is not in the type store: not served')
            continue
        plans.append(TopicPlan(topic, type_name, all(o.reliable for o in offered),
                               all(o.transient_local for o in offered)))
    return plans, reasons
