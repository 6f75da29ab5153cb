"""
The floor of bench/view_cpu.py: a node that only receives the view's topics, raw, and counts.

    .venv/bin/python bench/topic_sink.py      (started by bench/view_cpu.py beside the view)

It subscribes, on the runtime of ``WORM_RUNTIME``, to every topic the view serves by default
(worm_view.topics.DEFAULT_TOPICS under /worm) once it is in the graph, raw (the CDR bytes, as
the view takes them), best effort and volatile (matching every publisher), and does nothing
with a message but count it: its CPU is what receiving the same messages in Python costs on
that runtime, before the view's own work (the channel log, the scene's frames).
"""

from __future__ import annotations

import sys
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_view.topics import DEFAULT_TOPICS, resolve


class TopicSink(ros.Node):
    """Raw subscriptions to the view's topics; counts, nothing else."""

    def __init__(self) -> None:
        super().__init__('topic_sink')
        self.wanted = [resolve(t, '/worm') for t in DEFAULT_TOPICS]
        self.count = 0
        self.subscribed: set[str] = set()
        self.qos = ros.QoSProfile(depth=10, reliability=ros.ReliabilityPolicy.BEST_EFFORT,
                                  durability=ros.DurabilityPolicy.VOLATILE)
        self.create_timer(0.5, self._discover)
        self.get_logger().info(f'sink up: {len(self.wanted)} topics')

    def _discover(self) -> None:
        graph = dict(self.get_topic_names_and_types())
        for topic in self.wanted:
            types = graph.get(topic)
            if topic in self.subscribed or not types:
                continue
            self.create_subscription(messages.get(types[0]), topic, self._take, self.qos,
                                     raw=True)
            self.subscribed.add(topic)

    def _take(self, data: Any) -> None:
        self.count += 1

    def destroy_node(self) -> Any:
        """Say how many messages arrived."""
        self.get_logger().info(f'sink received {self.count} messages on '
                               f'{len(self.subscribed)} topics')
        return super().destroy_node()


if __name__ == '__main__':
    sys.exit(spin_node(TopicSink, sys.argv))
