"""
The node runtime: real rclpy where it imports, else the Cyclone DDS backend with rclpy's API.

Node modules import ROS only through this module (and ``worm_common.messages``)::

    from worm_common import ros

    class Talker(ros.Node): ...

``WORM_RUNTIME=rclpy`` or ``WORM_RUNTIME=dds`` forces a backend; a forced backend that cannot be
loaded is an error that says why. ``BACKEND`` names the one in use.

One name is ours, not rclpy's: ``GraphWaiter(context)``, whose ``wait(timeout_sec)`` sleeps until
the ROS graph changes (True) or the timeout. rclpy has no public graph-event wait, so under rclpy
it sleeps out the timeout and says True (look again); ``close()`` ends it.
"""

from __future__ import annotations

from collections.abc import Sequence
import importlib
import os
import sys
import time
from typing import Any, TYPE_CHECKING

from worm_common.errors import RuntimeBackendError


__all__ = [
    'BACKEND', 'Clock', 'ClockType', 'Duration', 'DurabilityPolicy', 'ExternalShutdownException',
    'FloatingPointRange', 'GraphWaiter', 'HistoryPolicy', 'IntegerRange', 'Node', 'Parameter',
    'ParameterDescriptor', 'ParameterType', 'QoSProfile', 'ReliabilityPolicy',
    'SetParametersResult', 'SingleThreadedExecutor', 'Time', 'init', 'ok',
    'qos_profile_sensor_data', 'qos_profile_system_default', 'select_backend', 'shutdown', 'spin',
    'spin_once', 'spin_until_future_complete', 'try_shutdown',
]

def select_backend(env: dict[str, str] | None = None) -> str:
    """'rclpy' if it imports (or is forced), else 'dds'; a forced backend must load."""
    env = dict(os.environ) if env is None else env
    forced = env.get('WORM_RUNTIME', '').strip().lower()
    if forced not in ('', 'rclpy', 'dds'):
        raise RuntimeBackendError(f'WORM_RUNTIME={forced!r}: expected rclpy or dds')
    if forced in ('', 'rclpy'):
        try:
            importlib.import_module('rclpy')
            return 'rclpy'
        except ImportError as err:
            if forced == 'rclpy':
                raise RuntimeBackendError(
                    f'WORM_RUNTIME=rclpy but rclpy does not import ({err}); source a ROS 2 '
                    'Jazzy installation (source /opt/ros/jazzy/setup.bash) or unset '
                    'WORM_RUNTIME to use the built-in DDS backend') from err
    try:
        importlib.import_module('cyclonedds')
    except ImportError as err:
        raise RuntimeBackendError(
            f'the DDS backend needs the cyclonedds package ({err}); install it with '
            "pip install 'cyclonedds>=11.0.1,<12' or use rclpy") from err
    return 'dds'


class _SleepingGraphWaiter:
    """rclpy has no public wait on graph events: ``wait`` sleeps out the timeout."""

    def __init__(self, context: object, entities: Sequence[object] = ()) -> None:
        self._context = context

    def wait(self, timeout_sec: float) -> bool:
        """Sleep ``timeout_sec``; True: the graph may have changed, look again."""
        time.sleep(timeout_sec)
        return True

    def close(self) -> None:
        """Nothing to release."""


BACKEND = select_backend()
#: The graph waiter of the backend (see the module's docstring).
GraphWaiter: Any

# mypy reads the DDS backend's branch: it has rclpy's API, typed (rclpy ships no stubs).
if TYPE_CHECKING or BACKEND != 'rclpy':
    from worm_common.dds import (
        init,
        ok,
        shutdown,
        spin,
        spin_once,
        spin_until_future_complete,
        try_shutdown,
    )
    from worm_common.dds import waiting as _waiting
    from worm_common.dds.executor import ExternalShutdownException, SingleThreadedExecutor
    from worm_common.dds.node import Node
    from worm_common.dds.parameter import (
        FloatingPointRange,
        IntegerRange,
        Parameter,
        ParameterDescriptor,
        ParameterType,
        SetParametersResult,
    )
    from worm_common.dds.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        qos_profile_sensor_data,
        qos_profile_system_default,
        QoSProfile,
        ReliabilityPolicy,
    )
    from worm_common.dds.time import Clock, ClockType, Duration, Time

    GraphWaiter = _waiting.GraphWaiter
else:
    from rcl_interfaces.msg import (
        FloatingPointRange,
        IntegerRange,
        ParameterDescriptor,
        ParameterType,
        SetParametersResult,
    )
    from rclpy import ok, shutdown, spin, spin_once, spin_until_future_complete, try_shutdown
    from rclpy.clock import Clock, ClockType
    from rclpy.duration import Duration
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        qos_profile_sensor_data,
        qos_profile_system_default,
        QoSProfile,
        ReliabilityPolicy,
    )
    from rclpy.time import Time

    def init(*, args: list[str] | None = None, context: Any = None, domain_id: int | None = None,
             signal_handler_options: Any = None) -> None:
        """``rclpy.init``, with SIGINT's KeyboardInterrupt back first (worm_common.startup).

        rclpy's handler chains to the handler it finds; the start-up guard's SIG_DFL would
        leave SIGINT without its KeyboardInterrupt.
        """
        import rclpy

        from worm_common.startup import restore_keyboard_interrupt
        restore_keyboard_interrupt()
        _quiet_half_built_executors()
        rclpy.init(args=args, context=context, domain_id=domain_id,
                   signal_handler_options=signal_handler_options)

    def _quiet_half_built_executors() -> None:
        """
        Drop the one noise rclpy (Jazzy) prints when a signal interrupts an executor's build.

        ``Executor.__init__`` sets ``_sigint_gc`` last; when SIGINT (KeyboardInterrupt) or
        SIGTERM (the context shut down) interrupts it, ``__del__`` reads the missing attribute
        and Python prints 'Exception ignored in ... AttributeError' with a traceback. Nothing
        was lost: that one is dropped, every other unraisable error goes to the usual hook.
        """
        previous = sys.unraisablehook
        if getattr(previous, 'worm_quiet', False):
            return

        def hook(unraisable: Any) -> None:
            exc = unraisable.exc_value
            if isinstance(exc, AttributeError) and getattr(exc, 'name', '') == '_sigint_gc':
                return
            previous(unraisable)

        hook.worm_quiet = True  # type: ignore[attr-defined]
        sys.unraisablehook = hook

    GraphWaiter = _SleepingGraphWaiter
