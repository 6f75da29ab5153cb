"""Shared by the test probes: spin a node, fed with orders read line by line from a FIFO."""

import sys
import threading
from typing import Any, Callable

from worm_common.node_main import spin_node


def _read(node: Any, path: str, handle: Callable[[Any, str], None]) -> None:
    with open(path, encoding='utf-8') as fifo:
        for line in fifo:
            if line.strip():
                handle(node, line)


def spin_with_orders(make: Callable[[], Any], handle: Callable[[Any, str], None],
                     args: Any = None) -> None:
    """``spin_node(make)``; if argv[1] names a FIFO, each non-empty line goes to ``handle``."""
    def build() -> Any:
        node = make()
        paths = [a for a in sys.argv[1:2] if a != '--ros-args']
        if paths:
            threading.Thread(target=_read, args=(node, paths[0], handle), daemon=True).start()
        return node
    spin_node(build, args)
