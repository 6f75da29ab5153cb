"""
The ``main`` of every node, once: rclpy's Jazzy form, hardened for launch files.

init, build the node, spin until SIGINT/SIGTERM (KeyboardInterrupt or ExternalShutdownException),
then ``destroy_node()`` and ``try_shutdown()``. Two additions, each found running under real
rclpy: a second Ctrl-C (terminal and launcher both send one) is ignored during shutdown so that
``destroy_node`` (servos made safe, bags closed) completes, and an error raised after the context
shut down (a publish racing SIGTERM) ends the node quietly.
"""

from __future__ import annotations

import signal
from typing import Any, Callable

from worm_common import ros


__all__ = ['spin_node']


def spin_node(make_node: Callable[[], Any], args: list[str] | None = None,
              refused: tuple[type[BaseException], ...] = ()) -> int:
    """Run the node ``make_node()`` builds until shutdown; 1 if it raised one of ``refused``."""
    ros.init(args=args)
    node = None
    code = 0
    try:
        node = make_node()
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except refused:
        code = 1        # the node logged why (e.g. a start-up parameter it refuses)
    except Exception:
        if ros.ok():
            raise
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
    return code
