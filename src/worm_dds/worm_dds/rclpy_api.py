"""
The module-level functions of ``rclpy`` on the built-in runtime.

They mirror ``rclpy``'s: ``init``, ``shutdown``, ``try_shutdown``, ``ok``,
``spin``, ``spin_once``, ``spin_until_future_complete``, ``get_global_executor``.
"""

from __future__ import annotations

from typing import Any

from worm_dds.context import Context, get_default_context, signal_bridge
from worm_dds.executor import ExternalShutdownException, SingleThreadedExecutor


__all__ = ['Context', 'ExternalShutdownException', 'SingleThreadedExecutor', 'get_default_context',
           'get_global_executor', 'init', 'ok', 'shutdown', 'spin', 'spin_once',
           'spin_until_future_complete', 'try_shutdown']

_executor: SingleThreadedExecutor | None = None


def init(*, args: list[str] | None = None, context: Context | None = None,
         domain_id: int | None = None, signal_handler_options: Any = None) -> None:
    """Initialise the context (default: the global one) and install the signal handlers."""
    ctx = get_default_context() if context is None else context
    ctx.init(args, domain_id=domain_id)
    if ctx is get_default_context() and signal_handler_options is None:
        signal_bridge.install()


def ok(*, context: Context | None = None) -> bool:
    """True if the context is initialised and not shut down."""
    return (get_default_context() if context is None else context).ok()


def shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    """Shut the context down (RuntimeError if it already was)."""
    ctx = get_default_context() if context is None else context
    ctx.shutdown()
    if uninstall_handlers or (uninstall_handlers is None and ctx is get_default_context()):
        signal_bridge.uninstall()


def try_shutdown(*, context: Context | None = None) -> None:
    """Shut the context down unless it already was."""
    ctx = get_default_context() if context is None else context
    ctx.try_shutdown()
    if ctx is get_default_context():
        signal_bridge.uninstall()


def get_global_executor() -> SingleThreadedExecutor:
    """The executor used by spin() and spin_once() without an executor argument."""
    global _executor
    if _executor is None:
        _executor = SingleThreadedExecutor()

        def reset() -> None:
            global _executor
            if _executor is not None:
                _executor.shutdown()
            _executor = None
        get_default_context().on_shutdown(reset)
    return _executor


def spin_once(node: Any, *, executor: SingleThreadedExecutor | None = None,
              timeout_sec: float | None = None) -> None:
    """Execute one round of work for ``node``."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_once(timeout_sec=timeout_sec)
    finally:
        executor.remove_node(node)


def spin(node: Any, executor: SingleThreadedExecutor | None = None) -> None:
    """Execute work for ``node`` until the context shuts down."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        while executor.context.ok():
            executor.spin_once()
    finally:
        executor.remove_node(node)


def spin_until_future_complete(node: Any, future: Any,
                               executor: SingleThreadedExecutor | None = None,
                               timeout_sec: float | None = None) -> None:
    """Execute work for ``node`` until ``future`` is done or the timeout passes."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec)
    finally:
        executor.remove_node(node)
