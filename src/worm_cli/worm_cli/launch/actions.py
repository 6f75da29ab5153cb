"""The plan a launch file is read into: declared arguments and the nodes to start."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Union

from worm_dds.names import validate_namespace


__all__ = ['combine_namespace', 'ScalarValue', 'DeclaredArgument', 'ParamValueArg',
           'ParamFileArg', 'NodeAction', 'ExecuteAction', 'ProcessAction', 'LaunchPlan',
           'render_parameter_value']

ScalarValue = Union[bool, int, float, str]


@dataclass(frozen=True)
class DeclaredArgument:
    """An ``arg`` of a launch file."""

    name: str
    default: str | None
    description: str
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class ParamValueArg:
    """A node parameter given by value."""

    name: str
    value: ScalarValue | tuple[ScalarValue, ...]


@dataclass(frozen=True)
class ParamFileArg:
    """A node parameter file (``param: [{from: path}]``)."""

    path: str


@dataclass(frozen=True)
class NodeAction:
    """One node to start: everything ``worm run`` needs, substitutions done."""

    package: str
    executable: str
    name: str | None = None
    namespace: str | None = None
    parameters: tuple[ParamValueArg | ParamFileArg, ...] = ()
    remaps: tuple[tuple[str, str], ...] = ()
    arguments: tuple[str, ...] = ()
    ros_arguments: tuple[str, ...] = ()
    exec_name: str | None = None
    output: str = 'screen'
    respawn: bool = False
    respawn_delay: float = 0.0
    shutdown_on_exit: bool = False
    #: Extra environment of this node's process (launch_ros's ``env`` entries).
    env: tuple[tuple[str, str], ...] = ()

    def node_argv(self) -> list[str]:
        """Arguments after ``worm run <pkg> <exec>``, in launch_ros's order."""
        argv = list(self.arguments)
        if self.ros_arguments:
            argv += ['--ros-args', *self.ros_arguments]
        argv.append('--ros-args')
        if self.name is not None:
            argv += ['-r', f'__node:={self.name}']
        if self.namespace is not None:
            argv += ['-r', f'__ns:={self.namespace}']
        for param in self.parameters:
            if isinstance(param, ParamFileArg):
                argv += ['--params-file', param.path]
            else:
                argv += ['-p', f'{param.name}:={render_parameter_value(param.value)}']
        for src, dst in self.remaps:
            argv += ['-r', f'{src}:={dst}']
        return argv


@dataclass(frozen=True)
class ExecuteAction:
    """An ``executable``: a plain command (launch's ExecuteProcess), substitutions done."""

    cmd: tuple[str, ...]
    name: str | None = None
    cwd: str | None = None
    output: str = 'screen'
    respawn: bool = False
    respawn_delay: float = 0.0
    shutdown_on_exit: bool = False
    env: tuple[tuple[str, str], ...] = ()


ProcessAction = Union[NodeAction, ExecuteAction]


@dataclass(frozen=True)
class LaunchPlan:
    """Result of reading a launch file: its processes and the arguments it declares."""

    nodes: tuple[NodeAction, ...]
    arguments: tuple[DeclaredArgument, ...]
    configurations: Mapping[str, str] = field(default_factory=dict)
    #: Command-line arguments no ``arg`` declares (``worm launch`` refuses them).
    undeclared: tuple[str, ...] = ()
    #: Nodes and executables in the order the file starts them (``nodes`` when not given).
    processes: tuple[ProcessAction, ...] = ()

    def ordered(self) -> tuple[ProcessAction, ...]:
        """What to start, in order."""
        return self.processes or self.nodes


def render_parameter_value(value: ScalarValue | Sequence[ScalarValue]) -> str:
    """A value as ``-p`` text that rcl types back to the same value."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    return '[' + ', '.join(render_parameter_value(v) for v in value) + ']'


def combine_namespace(base: str | None, ns: str | None) -> str | None:
    """A node's namespace ``ns`` under the pushed ``base``, as launch_ros combines them."""
    if ns is None:
        combined = base
    elif not base or ns.startswith('/'):
        combined = ns
    else:
        combined = ('' if base == '/' else base) + '/' + ns
    if combined is None:
        return None
    if combined != '/':
        combined = combined.rstrip('/')
    combined = combined if combined.startswith('/') else '/' + combined
    validate_namespace(combined)
    return combined
