"""
The node runtime: real rclpy where it imports, else the Cyclone DDS backend with rclpy's API.

Node modules import ROS only through this module (and ``worm_common.messages``)::

    from worm_common import ros

    class Talker(ros.Node): ...

Unset, ``WORM_RUNTIME`` means rclpy where it imports with worm_msgs beside it (a ROS 2 Jazzy, or
the venv of ./dev with Jazzy's rclpy from PyPI), else the DDS backend. ``WORM_RUNTIME=rclpy`` or
``WORM_RUNTIME=dds`` forces a backend; a forced backend that cannot be loaded is an error that says
why. ``BACKEND`` names the one in use, ``runtime_info()`` its version and RMW.

One name is ours, not rclpy's: ``GraphWaiter(context)``, whose ``wait(timeout_sec)`` sleeps until
the ROS graph changes (True) or the timeout. rclpy has no public graph-event wait, so under rclpy
it sleeps out the timeout and says True (look again); ``close()`` ends it.
"""

from __future__ import annotations

from collections.abc import Sequence
import importlib
import importlib.util
import os
from pathlib import Path
import re
import sys
import time
from typing import Any, TYPE_CHECKING
import warnings

from worm_common.errors import RuntimeBackendError


__all__ = [
    'ActionClient', 'ActionServer', 'BACKEND', 'CancelResponse', 'GoalResponse',
    'PARAMETER_REFUSALS', 'Clock', 'ClockType', 'Duration', 'DurabilityPolicy',
    'ExternalShutdownException',
    'FloatingPointRange', 'GraphWaiter', 'HistoryPolicy', 'IntegerRange', 'Node', 'Parameter',
    'ParameterDescriptor', 'ParameterType', 'QoSProfile', 'ReliabilityPolicy',
    'SetParametersResult', 'SingleThreadedExecutor', 'Time', 'WAKE_S', 'executor_name', 'init',
    'node_executor', 'ok',
    'qos_profile_sensor_data', 'qos_profile_system_default', 'remove_ros_args', 'runtime_info',
    'select_backend',
    'shutdown', 'spin', 'spin_once', 'spin_until_future_complete', 'try_shutdown',
]

#: Longest wait of one ``spin_once`` of a node's executor (``node_executor``). Jazzy's
#: EventsExecutor (rclpy 7.1.6) runs no timer in a ``spin()`` or in a ``spin_once()`` without a
#: timeout: it blocks for ever there, deaf to shutdown too. Spin it in slices of this.
WAKE_S = 0.5

#: What ``declare_parameter`` raises for an override it refuses (wrong type, out of range).
PARAMETER_REFUSALS: tuple[type[Exception], ...]

#: Interface packages the nodes need beside rclpy (PyPI's rclpy has neither: ./dev builds them).
RCLPY_INTERFACES = ('worm_msgs', 'tf2_msgs')


def rclpy_missing() -> str | None:
    """Why rclpy cannot run our nodes here (rclpy or an interface package absent), or None."""
    try:
        importlib.import_module('rclpy')
    except ImportError as err:
        return f'rclpy does not import ({err})'
    absent = [p for p in RCLPY_INTERFACES if importlib.util.find_spec(p) is None]
    if absent:
        return (f'rclpy imports but {" and ".join(absent)} do not (build them: ./dev setup, '
                'or colcon build in a ROS 2 workspace)')
    return None


def select_backend(env: dict[str, str] | None = None) -> str:
    """'rclpy' if it runs our nodes here (or is forced), else 'dds'; a forced backend must load."""
    env = dict(os.environ) if env is None else env
    forced = env.get('WORM_RUNTIME', '').strip().lower()
    if forced not in ('', 'rclpy', 'dds'):
        raise RuntimeBackendError(f'WORM_RUNTIME={forced!r}: expected rclpy or dds')
    if forced in ('', 'rclpy'):
        why = rclpy_missing()
        if why is None:
            return 'rclpy'
        if forced == 'rclpy':
            raise RuntimeBackendError(
                f'WORM_RUNTIME=rclpy but {why}; run ./dev setup (Linux x86_64, CPython '
                '3.10-3.13) or source a ROS 2 Jazzy installation, or unset WORM_RUNTIME to '
                'use the built-in DDS backend')
    for module, install in (('worm_dds', 'the worm_dds package (pip install -e src/worm_dds)'),
                            ('cyclonedds', "pip install 'cyclonedds>=11.0.1,<12'")):
        try:
            importlib.import_module(module)
        except ImportError as err:
            raise RuntimeBackendError(
                f'the built-in runtime needs {module} ({err}); install {install}, or use '
                'rclpy') from err
    return 'dds'


def remove_ros_args(args: Sequence[str]) -> list[str]:
    """``args`` without its ROS arguments (``--ros-args`` ... ``--``), as rclpy's utility does."""
    if BACKEND == 'rclpy':
        from rclpy.utilities import remove_ros_args as rclpy_remove_ros_args
        return list(rclpy_remove_ros_args(list(args)))
    from worm_dds.rosargs import remove_ros_args as dds_remove_ros_args
    return dds_remove_ros_args(args)


def runtime_info() -> dict[str, str]:
    """The runtime in use: ``runtime`` (rclpy or dds), its ``version`` and the ``rmw``."""
    if BACKEND == 'rclpy':
        from rclpy.utilities import get_rmw_implementation_identifier
        return {'runtime': 'rclpy', 'version': _rclpy_version(),
                'rmw': str(get_rmw_implementation_identifier())}
    from importlib import metadata  # here, not at import: 0.05-0.1 s of every node's start
    return {'runtime': 'dds', 'version': f'cyclonedds {metadata.version("cyclonedds")}',
            'rmw': 'built-in (rmw_cyclonedds_cpp wire layout)'}


def _rclpy_version() -> str:
    """The version of rclpy: its PyPI wheel's, or the package.xml of a ROS 2 installation."""
    from importlib import metadata
    for dist in ('ros-rclpy', 'rclpy'):
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            pass
    try:
        from ament_index_python.packages import get_package_share_directory
        xml = Path(get_package_share_directory('rclpy'), 'package.xml').read_text()
        found = re.search(r'<version>([^<]+)</version>', xml)
        return found.group(1) if found else 'unknown'
    except Exception:  # no ament index: a version we cannot tell is not an error
        return 'unknown'


#: Longest sleep of a graph wait under rclpy, which has no public wait on graph events: a
#: publisher that appears is seen within this (the recorder subscribes to it then). At 0.1 s
#: the recorder's looks took enough CPU on 2 cores to cost the bus its 50 Hz (43.9 Hz).
GRAPH_POLL_S = 0.2


class _SleepingGraphWaiter:
    """rclpy has no public wait on graph events: ``wait`` sleeps ``GRAPH_POLL_S`` at most."""

    def __init__(self, context: object, entities: Sequence[object] = ()) -> None:
        self._context = context

    def wait(self, timeout_sec: float) -> bool:
        """Sleep up to ``timeout_sec`` (GRAPH_POLL_S at most); True: the graph may have changed."""
        time.sleep(max(0.0, min(timeout_sec, GRAPH_POLL_S)))
        return True

    def close(self) -> None:
        """Nothing to release."""


BACKEND = select_backend()
#: The graph waiter of the backend (see the module's docstring).
GraphWaiter: Any

# mypy reads the DDS backend's branch: it has rclpy's API, typed (rclpy ships no stubs).
if TYPE_CHECKING or BACKEND != 'rclpy':
    from worm_dds import waiting as _waiting
    from worm_dds.action import ActionClient, ActionServer, CancelResponse, GoalResponse
    from worm_dds.executor import ExternalShutdownException, SingleThreadedExecutor
    from worm_dds.node import Node
    from worm_dds.parameter import (
        FloatingPointRange,
        IntegerRange,
        InvalidParameterTypeException,
        InvalidParameterValueException,
        Parameter,
        ParameterDescriptor,
        ParameterType,
        SetParametersResult,
    )
    from worm_dds.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        qos_profile_sensor_data,
        qos_profile_system_default,
        QoSProfile,
        ReliabilityPolicy,
    )
    from worm_dds.rclpy_api import (
        init,
        ok,
        shutdown,
        spin,
        spin_once,
        spin_until_future_complete,
        try_shutdown,
    )
    from worm_dds.time import Clock, ClockType, Duration, Time

    GraphWaiter = _waiting.GraphWaiter

    def executor_name() -> str:
        """The kind of executor ``node_executor`` makes (the backend has one)."""
        return 'single (the built-in one)'

    def node_executor() -> SingleThreadedExecutor:
        """The executor a node's ``main`` spins in (the backend has one kind)."""
        return SingleThreadedExecutor()
else:
    from rcl_interfaces.msg import (
        FloatingPointRange,
        IntegerRange,
        ParameterDescriptor,
        ParameterType,
        SetParametersResult,
    )
    from rclpy import ok, shutdown, spin, spin_once, spin_until_future_complete, try_shutdown
    from rclpy.action import ActionClient, ActionServer, CancelResponse, GoalResponse
    from rclpy.clock import Clock, ClockType
    from rclpy.duration import Duration
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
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
    from rclpy.signals import SignalHandlerOptions
    from rclpy.time import Time

    def init(*, args: list[str] | None = None, context: Any = None, domain_id: int | None = None,
             signal_handler_options: Any = None) -> None:
        """``rclpy.init``, with SIGINT's KeyboardInterrupt back first (worm_common.startup).

        Fast DDS gets our discovery profile where the user names none (worm_common.fastdds).

        rclpy's handler chains to the handler it finds; the start-up guard's SIG_DFL would
        leave SIGINT without its KeyboardInterrupt.
        """
        import rclpy

        from worm_common.fastdds import use_discovery_profile
        from worm_common.startup import restore_keyboard_interrupt
        restore_keyboard_interrupt()
        use_discovery_profile(os.environ)
        _quiet_half_built_executors()
        # A node built while a signal shuts the context down: rclpy warns that it cannot
        # finalize the rosout publisher it never finished; nothing was lost (the verb stops).
        warnings.filterwarnings('ignore', message='Failed to fini rosout publisher',
                                category=RuntimeWarning)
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

    def executor_name() -> str:
        """``WORM_EXECUTOR``: events (the default) or single; anything else is refused."""
        choice = os.environ.get('WORM_EXECUTOR', 'events').strip().lower()
        if choice not in ('events', 'single'):
            raise RuntimeBackendError(f'WORM_EXECUTOR={choice!r}: expected events or single')
        return choice

    def node_executor() -> Any:
        """
        The executor a node's ``main`` spins in, as ``executor_name()`` says.

        events is rclpy's EventsExecutor (``rclpy.experimental``, in Jazzy's rclpy 7.1): its
        loop is C++, and it costs a node a fraction of what the Python SingleThreadedExecutor
        costs at 50 Hz (bench/stack_cpu.py, docs/runtime.md).
        """
        if executor_name() == 'single':
            return SingleThreadedExecutor()
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()


PARAMETER_REFUSALS = (InvalidParameterTypeException, InvalidParameterValueException)


#: ``init(signal_handler_options=...)`` for a process that handles SIGINT and SIGTERM itself
#: (``node_main``); the built-in runtime installs none when given anything but None.
NO_SIGNAL_HANDLERS: Any = False
if BACKEND == 'rclpy' and not TYPE_CHECKING:
    NO_SIGNAL_HANDLERS = SignalHandlerOptions.NO
