"""
The CLI's waits on the ROS graph: until a condition holds, a timeout or a signal; with a hint.

On the built-in runtime a wait sleeps in one ``GraphWaiter`` (discovery, the matching of the
given entities, shutdown and signals wake it), made once per wait: a new waiter's discovery
readers start with every sample unread, which costs a pass over the whole graph. Under rclpy,
which has no public graph-event wait, it spins a node in 0.1 s slices, as rclpy's own waits poll.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import time
from typing import Any

from worm_cli.graph_hints import WaitHint


__all__ = ['wait_on_graph']

#: Longest sleep on the built-in runtime: a safety net, as in ``Context.wait_for`` [s].
RECHECK_S = 5.0
#: Slice of the rclpy waits [s].
RCLPY_SLICE_S = 0.1


def wait_on_graph(ros: Any, ready: Callable[[], bool], timeout: float | None, *,
                  node: Any, entities: Sequence[Any] = (), hint: WaitHint | None = None,
                  poll_s: float | None = None, poll_for: float = 0.0) -> bool:
    """
    Sleep until ``ready()`` (True) or ``timeout`` (False); SIGINT/SIGTERM raise.

    ``ros`` is ``worm_common.ros``; ``node`` one of ours (rclpy spins it; on the built-in
    runtime its context holds the wait). ``hint`` is polled whenever ``ready`` is looked at,
    and the wait wakes when it is first due. For the first ``poll_for`` seconds the built-in
    runtime also looks every ``poll_s`` (for what no graph event announces).
    """
    start = time.monotonic()
    end = None if timeout is None else start + timeout

    def look() -> bool:
        if hint is not None:
            hint.poll()
        return ready()
    if ros.BACKEND != 'dds':
        while not (done := look()) and ros.ok():
            if end is not None and time.monotonic() >= end:
                break
            ros.spin_once(node, timeout_sec=RCLPY_SLICE_S)
    else:
        waiter = ros.GraphWaiter(node.context, entities)
        try:
            while not (done := look()) and ros.ok():
                now = time.monotonic()
                if end is not None and now >= end:
                    break
                step = RECHECK_S if end is None else min(end - now, RECHECK_S)
                if poll_s is not None and now < start + poll_for:
                    step = min(step, poll_s)
                if hint is not None and (due := hint.due_in()) is not None:
                    step = min(step, max(due, 0.01))
                waiter.wait(step)
        finally:
            waiter.close()
    if not done and not ros.ok():
        raise ros.ExternalShutdownException()
    return done
