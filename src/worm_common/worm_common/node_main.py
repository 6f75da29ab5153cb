"""
The ``main`` of every node, once: rclpy's Jazzy form, hardened for launch files.

init, build the node, spin until SIGINT/SIGTERM (KeyboardInterrupt or ExternalShutdownException),
then ``destroy_node()`` and ``try_shutdown()``. Additions, each found running under real rclpy:
- More signals (a terminal's Ctrl-C and the launcher's SIGINT arrive together) are ignored from
  the start of the shutdown to the end of the process, so that ``destroy_node`` (servos made
  safe, bags closed) completes and the interpreter's finalization, which puts back SIGINT's
  default action, is not killed by one (exit -2 under ros2 launch). ``try_shutdown`` restores
  the handlers from before ``init``, so they are ignored again after it.
- A second KeyboardInterrupt that lands before the first was handled ends the node with 0 once
  its shutdown ran.
- An error raised after the context shut down (a publish racing SIGTERM) ends the node quietly.
- A node that refuses to start (StartRefusedError: it logged FATAL with the cause) ends with 1
  and no traceback after that line.
- Under rclpy, SIGINT and SIGTERM only ask the spin loop to stop (rclpy's own handlers are
  off): rclpy's shut the context down at once, under a callback that was running, and
  Jazzy's EventsExecutor then logged FATAL 'Exception in 'timers' callback' for the publish
  that failed (the controller's and the twin's at every Ctrl-C of a launch). The loop ends
  at its next turn (at most ``ros.WAKE_S``), and ``destroy_node`` (servos made safe) runs
  while the context still publishes.
"""

from __future__ import annotations

import signal
import threading
from typing import Any, Callable

from worm_common import ros
from worm_common.errors import StartRefusedError
from worm_common.startup import ignore_stop_signals


__all__ = ['spin_node']


def spin_node(make_node: Callable[[], Any], args: list[str] | None = None,
              refused: tuple[type[BaseException], ...] = ()) -> int:
    """Run the node ``make_node()`` builds until shutdown; 1 if it raised one of ``refused``."""
    stop = StopRequest()
    try:
        if ros.BACKEND == 'rclpy' and threading.current_thread() is threading.main_thread():
            ros.init(args=args, signal_handler_options=ros.NO_SIGNAL_HANDLERS)
            stop.install()
        else:
            ros.init(args=args)
    except KeyboardInterrupt:   # a SIGINT while the runtime starts: a stop, nothing built yet
        try:
            ros.try_shutdown()
        except Exception:  # half initialised: nothing more to release
            pass
        return 0
    try:
        return _run(make_node, refused, stop)
    except KeyboardInterrupt:   # a second SIGINT raced the first: _run's shutdown has run
        return 0


class StopRequest:
    """SIGINT and SIGTERM as a request the spin loop reads between its turns."""

    def __init__(self) -> None:
        self.signal = 0

    def install(self) -> None:
        """Handle both signals by this request from now on (main thread only)."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)

    def _on_signal(self, signum: int, frame: object) -> None:
        self.signal = signum


def _run(make_node: Callable[[], Any], refused: tuple[type[BaseException], ...],
         stop: StopRequest) -> int:
    node = None
    executor = None
    code = 0
    try:
        node = make_node()
        executor = ros.node_executor()
        executor.add_node(node)
        while ros.ok() and not stop.signal:
            executor.spin_once(timeout_sec=ros.WAKE_S)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except (StartRefusedError, *refused):  # type: ignore[misc]  # a tuple built at run time
        code = 1        # the node logged why (e.g. a start-up parameter it refuses)
    except Exception:
        if ros.ok():
            raise
    finally:
        ignore_stop_signals()
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
        ignore_stop_signals()
    return code
