"""In-process runtime tests share one DDS participant: keep it on loopback, in its own domain."""

from __future__ import annotations

from collections.abc import Callable, Iterator
import os
from typing import Any

import pytest


os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['CYCLONEDDS_URI'] = (
    '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
    f'</General><Discovery><Tag>worm-unit-{os.getpid()}</Tag></Discovery></Domain></CycloneDDS>')


@pytest.fixture
def node_factory() -> Iterator[Callable[..., Any]]:
    """
    ``make(name='probe', args=None, **node_kwargs)``: DDS-backend nodes in one context.

    The first call initialises the context with ``args`` (the process's command line after the
    program name); every node is destroyed and the context shut down after the test.
    """
    from worm_dds.node import Node
    from worm_dds.rclpy_api import init, try_shutdown
    made: list[Node] = []

    def make(name: str = 'probe', args: list[str] | None = None, **kw: Any) -> Node:
        assert not (made and args), 'command-line args are taken with the first node only'
        if not made:
            init(args=['prog', *(args or [])])
        node = Node(name, **kw)
        made.append(node)
        return node
    yield make
    for node in made:
        node.destroy_node()
    try_shutdown()
