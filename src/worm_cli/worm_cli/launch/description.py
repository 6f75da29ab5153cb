"""
ROS 2 YAML launch files read into a plan of nodes, without starting anything.

The subset of ``launch_yaml``/``launch_ros`` understood: a top-level ``launch:`` list of
``arg`` (name, default, description, choice), ``let`` (name, value), ``node`` (pkg, exec, name,
namespace, param, remap, args, ros_args, exec_name, output, respawn, respawn_delay, env,
``on_exit: shutdown``), ``executable`` (cmd, name, cwd, output, respawn, respawn_delay, env,
``on_exit: shutdown``), ``group`` (scoped children, with ``push-ros-namespace``) and
``include`` (file, arg; not scoped, as launch's); every action takes ``if``/``unless``. Node
parameters given by value are typed as launch_ros does (substitute, then read as YAML) and
passed with ``-p``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from worm_cli.errors import LaunchError
from worm_cli.launch.actions import (
    combine_namespace,
    DeclaredArgument,
    ExecuteAction,
    LaunchPlan,
    NodeAction,
    ParamFileArg,
    ParamValueArg,
    ProcessAction,
    render_parameter_value,
    ScalarValue,
)
from worm_cli.launch.substitutions import split_command_line, substitute, SubstitutionContext
from worm_dds.errors import NameValidationError
from worm_dds.names import validate_node_name


__all__ = ['DeclaredArgument', 'NodeAction', 'ExecuteAction', 'LaunchPlan', 'ParamValueArg',
           'ParamFileArg', 'parse_launch', 'load_launch_file', 'render_parameter_value']


@dataclass
class _Scope:
    ctx: SubstitutionContext
    namespace: str | None = None
    #: The arguments the nearest ``include`` passes (their values): the defaults shown.
    passed: Mapping[str, str] = field(default_factory=dict)


@dataclass
class _State:
    nodes: list[NodeAction] = field(default_factory=list)
    processes: list[ProcessAction] = field(default_factory=list)
    declared: list[DeclaredArgument] = field(default_factory=list)
    read_file: Callable[[Path], str] = Path.read_text


def _text(scope: _Scope, value: Any, what: str) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if not isinstance(value, (str, int, float)):
        raise LaunchError(f'{what} must be a string, got {value!r}')
    return substitute(str(value), scope.ctx)


def _opt(scope: _Scope, body: Mapping[str, Any], key: str, what: str) -> str | None:
    return None if body.get(key) is None else _text(scope, body[key], f'{what} {key!r}')


def _truth(text: str, what: str) -> bool:
    lowered = text.strip().lower()
    if lowered in ('true', '1'):
        return True
    if lowered in ('false', '0'):
        return False
    raise LaunchError(f"invalid condition expression '{text}' in {what}, expected one of "
                      "['true', 'false', '1', '0']")


def _enabled(scope: _Scope, body: Any, kind: str) -> bool:
    if not isinstance(body, Mapping):
        return True
    if 'if' in body and not _truth(_text(scope, body['if'], f'{kind} if'), f"{kind} 'if'"):
        return False
    return not ('unless' in body and _truth(
        _text(scope, body['unless'], f'{kind} unless'), f"{kind} 'unless'"))


def _require(body: Mapping[str, Any], key: str, kind: str) -> Any:
    if key not in body:
        raise LaunchError(f"Can not find attribute '{key}' in Entity '{kind}'")
    return body[key]


def _check_keys(body: Mapping[str, Any], kind: str, allowed: set[str]) -> None:
    unknown = sorted(set(body) - allowed - {'if', 'unless'})
    if unknown:
        raise LaunchError(f'Unexpected key(s) found in `{kind}`: {unknown}')


def _arg(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    _check_keys(body, 'arg', {'name', 'default', 'description', 'choice'})
    name = str(_require(body, 'name', 'arg'))
    choices = tuple(str(c['value']) for c in body.get('choice') or ())
    default = _opt(scope, body, 'default', 'arg')
    shown = scope.passed.get(name, None if 'default' not in body else str(body['default']))
    state.declared.append(DeclaredArgument(name, shown, str(body.get('description', '')),
                                           choices))
    configs = scope.ctx.configurations
    if name not in configs:
        if default is None:
            raise LaunchError(f"missing required launch argument '{name}' (description: "
                              f"'{body.get('description', '')}'), given: {sorted(configs)}")
        configs[name] = default
    if choices and configs[name] not in choices:
        raise LaunchError(f"argument '{name}' provided value '{configs[name]}' is not valid; "
                          f'valid options are: {list(choices)}')


def _let(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    _check_keys(body, 'let', {'name', 'value'})
    name = _text(scope, _require(body, 'name', 'let'), 'let name')
    scope.ctx.configurations[name] = _text(scope, _require(body, 'value', 'let'), 'let value')


def _typed(scope: _Scope, value: Any, name: str) -> ScalarValue:
    if not isinstance(value, str):
        if not isinstance(value, (bool, int, float)):
            raise LaunchError(f"parameter '{name}': unsupported value {value!r}")
        return value
    text = substitute(value, scope.ctx)
    try:
        loaded = yaml.safe_load(text) if text else ''
    except yaml.YAMLError as err:
        raise LaunchError(f"parameter '{name}': cannot read {text!r} as YAML: {err}") from err
    if isinstance(loaded, list):
        raise LaunchError(f"parameter '{name}': give a list as a YAML list, not {text!r}")
    if not isinstance(loaded, (bool, int, float, str)):
        raise LaunchError(f"parameter '{name}': allowed value types are bool, int, float, str "
                          f'and lists of one of them, got {text!r}')
    return loaded


def _param_values(scope: _Scope, entry: Mapping[str, Any], prefix: str) -> list[ParamValueArg]:
    name = prefix + _text(scope, _require(entry, 'name', 'param'), 'param name')
    if 'param' in entry:
        return [p for child in entry['param'] for p in _param_values(scope, child, name + '.')]
    raw = _require(entry, 'value', 'param')
    if isinstance(raw, list):
        items = tuple(_typed(scope, v, name) for v in raw)
        if not items or len({type(v) for v in items}) != 1:
            raise LaunchError(f"parameter '{name}': expected a non-empty sequence, with items "
                              'of uniform type')
        return [ParamValueArg(name, items)]
    return [ParamValueArg(name, _typed(scope, raw, name))]


def _namespace(scope: _Scope, ns: str | None) -> str | None:
    return combine_namespace(scope.namespace, ns)


def _node(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    _check_keys(body, 'node', {'pkg', 'exec', 'name', 'namespace', 'param', 'remap', 'args',
                               'ros_args', 'exec_name', 'output', 'respawn', 'respawn_delay',
                               'on_exit', 'env'})
    pkg = _opt(scope, body, 'pkg', 'node')
    executable = _text(scope, _require(body, 'exec', 'node'), 'node exec')
    if pkg is None:
        raise LaunchError(f"node '{executable}': 'pkg' is required to find the executable")
    name = _opt(scope, body, 'name', 'node')
    try:
        if name is not None:
            validate_node_name(name)
        namespace = _namespace(scope, _opt(scope, body, 'namespace', 'node'))
    except NameValidationError as err:
        raise LaunchError(f"node '{executable}' of package '{pkg}': {err}") from err
    params: list[ParamValueArg | ParamFileArg] = []
    for entry in body.get('param') or ():
        if 'from' in entry:
            params.append(ParamFileArg(_text(scope, entry['from'], 'param from')))
        else:
            params.extend(_param_values(scope, entry, ''))
    remaps = tuple((_text(scope, _require(r, 'from', 'remap'), 'remap from'),
                    _text(scope, _require(r, 'to', 'remap'), 'remap to'))
                   for r in body.get('remap') or ())
    output, respawn, delay, on_exit, env = _process_attributes(scope, body, 'node')
    node = NodeAction(
        pkg, executable, name, namespace, tuple(params), remaps,
        _command_line(scope, body, 'args'), _command_line(scope, body, 'ros_args'),
        _opt(scope, body, 'exec_name', 'node'), output, respawn, delay, on_exit, env)
    state.nodes.append(node)
    state.processes.append(node)


def _process_attributes(scope: _Scope, body: Mapping[str, Any], kind: str
                        ) -> tuple[str, bool, float, bool, tuple[tuple[str, str], ...]]:
    """output, respawn, respawn_delay, on_exit (shutdown or not) and env of a process."""
    on_exit = _opt(scope, body, 'on_exit', kind)
    if on_exit not in (None, 'shutdown'):
        raise LaunchError(f"Attribute on_exit of Entity {kind} expected to be shutdown but got "
                          f"'{on_exit}'")
    respawn = _opt(scope, body, 'respawn', kind)
    delay = _opt(scope, body, 'respawn_delay', kind) or '0.0'
    try:
        respawn_delay = float(delay)
    except ValueError:
        raise LaunchError(f"{kind} 'respawn_delay': expected a number, got '{delay}'") from None
    env = tuple((_text(scope, _require(e, 'name', 'env'), 'env name'),
                 _text(scope, _require(e, 'value', 'env'), 'env value'))
                for e in body.get('env') or ())
    return (_opt(scope, body, 'output', kind) or 'screen',
            respawn is not None and _truth(respawn, f'{kind} respawn'), respawn_delay,
            on_exit == 'shutdown', env)


def _executable(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    """An ``executable`` (ExecuteProcess): ``cmd`` split as ``args`` is, values kept whole."""
    _check_keys(body, 'executable', {'cmd', 'name', 'cwd', 'output', 'respawn',
                                     'respawn_delay', 'on_exit', 'env'})
    _require(body, 'cmd', 'executable')
    cmd = _command_line(scope, body, 'cmd', 'executable')
    if not cmd:
        raise LaunchError("executable: 'cmd' is empty")
    output, respawn, delay, on_exit, env = _process_attributes(scope, body, 'executable')
    state.processes.append(ExecuteAction(
        cmd, _opt(scope, body, 'name', 'executable'), _opt(scope, body, 'cwd', 'executable'),
        output, respawn, delay, on_exit, env))


def _command_line(scope: _Scope, body: Mapping[str, Any], key: str,
                  kind: str = 'node') -> tuple[str, ...]:
    raw = body.get(key)
    if raw is not None and not isinstance(raw, (str, int, float)):
        raise LaunchError(f'{kind} {key!r} must be a string, got {raw!r}')
    try:
        return () if raw is None else tuple(split_command_line(str(raw), scope.ctx))
    except ValueError as err:  # shlex: an unclosed quote
        raise LaunchError(f'{kind} {key!r} {raw!r}: {err}') from err


def _push_namespace(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    _check_keys(body, 'push-ros-namespace', {'namespace'})
    pushed = _text(scope, _require(body, 'namespace', 'push-ros-namespace'), 'namespace')
    try:
        scope.namespace = _namespace(scope, pushed)
    except NameValidationError as err:
        raise LaunchError(f"push-ros-namespace '{pushed}': {err}") from err


def _group(scope: _Scope, body: Any, state: _State) -> None:
    children = body if isinstance(body, list) else _require(body, 'children', 'group')
    if isinstance(body, Mapping):
        _check_keys(body, 'group', {'children', 'scoped', 'forwarding'})
    scoped = not isinstance(body, Mapping) or str(body.get('scoped', True)).lower() != 'false'
    inner = _Scope(replace(scope.ctx, configurations=dict(scope.ctx.configurations)),
                   scope.namespace, scope.passed) if scoped else scope
    _actions(inner, children, state)


def _include(scope: _Scope, body: Mapping[str, Any], state: _State) -> None:
    """Not scoped, as launch's IncludeLaunchDescription: what it sets stays set after it."""
    _check_keys(body, 'include', {'file', 'arg'})
    path = Path(_text(scope, _require(body, 'file', 'include'), 'include file'))
    passed = {}
    for entry in body.get('arg') or ():
        name = _text(scope, _require(entry, 'name', 'arg'), 'arg name')
        passed[name] = _text(scope, _require(entry, 'value', 'arg'), 'arg value')
    scope.ctx.configurations.update(passed)
    try:
        text = state.read_file(path)
    except OSError as err:
        raise LaunchError(f'cannot read included launch file {str(path)!r}: {err}') from err
    inner = _Scope(replace(scope.ctx, current_file=path), scope.namespace,  # same configurations
                   passed)
    _actions(inner, _root_list(text, str(path)), state)
    scope.namespace = inner.namespace


_ACTIONS: dict[str, Callable[[_Scope, Any, _State], None]] = {
    'arg': _arg, 'let': _let, 'node': _node, 'executable': _executable, 'group': _group,
    'include': _include,
    'push-ros-namespace': _push_namespace, 'push_ros_namespace': _push_namespace,
}


def _actions(scope: _Scope, entries: Any, state: _State) -> None:
    if not isinstance(entries, list):
        raise LaunchError(f'expected a list of actions, got {entries!r}')
    for entry in entries:
        if not isinstance(entry, Mapping) or len(entry) != 1:
            raise LaunchError('Subentities must be a dictionary with only one key, which is '
                              f'the entity type; got {entry!r}')
        (kind, body), = entry.items()
        if kind not in _ACTIONS:
            raise LaunchError(f"unknown launch action '{kind}'; supported: {sorted(_ACTIONS)}")
        if body is None:
            body = {}
        if _enabled(scope, body, kind):
            _ACTIONS[kind](scope, body, state)


def _root_list(text: str, source: str) -> Any:
    try:
        root = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise LaunchError(f'{source}: malformed YAML: {err}') from err
    if not isinstance(root, Mapping) or set(root) != {'launch'}:
        raise LaunchError(f"{source}: a YAML launch file has one top-level key, 'launch'")
    return root['launch'] or []


def parse_launch(text: str, arguments: Mapping[str, str], *,
                 context: SubstitutionContext | None = None, source: Path | None = None,
                 read_file: Callable[[Path], str] = Path.read_text) -> LaunchPlan:
    """
    Read a YAML launch description with command-line ``arguments`` (``name:=value`` pairs).

    Raises LaunchError for malformed files, failed substitutions and missing required
    arguments. Arguments that no ``arg`` declares are set anyway, as ros2 launch sets them;
    the plan names them in ``undeclared`` (``worm launch`` refuses them). An argument declared
    twice (a file and the file it includes) is shown as first declared; one declared only in
    an included file shows, as its default, the value the ``include`` passes, if any.
    """
    ctx = replace(context or SubstitutionContext(), configurations=dict(arguments),
                  current_file=source)
    state = _State(read_file=read_file)
    where = str(source) if source is not None else '<launch>'
    try:
        _actions(_Scope(ctx), _root_list(text, where), state)
    except LaunchError as err:
        raise LaunchError(f'{where}: {err}' if not str(err).startswith(where) else str(err)
                          ) from err
    first: dict[str, DeclaredArgument] = {}
    for argument in state.declared:
        first.setdefault(argument.name, argument)
    declared = tuple(first.values())
    undeclared = tuple(sorted(set(arguments) - set(first)))
    return LaunchPlan(tuple(state.nodes), declared, ctx.configurations, undeclared,
                      tuple(state.processes))


def load_launch_file(path: Path, arguments: Mapping[str, str], *,
                     context: SubstitutionContext | None = None) -> LaunchPlan:
    """:func:`parse_launch` on the file at ``path``."""
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as err:
        raise LaunchError(f'cannot read launch file {str(path)!r}: {err}') from err
    return parse_launch(text, arguments, context=context, source=path)
