"""
ROS 2 parameter YAML files and ``-p`` values, typed and matched as rcl_yaml_param_parser does.

Scalars are typed by rcl's rules, not YAML's: a quoted scalar or one tagged ``!!str`` is a
string; otherwise ``y/yes/true/on`` (and capitalised forms) are booleans, then anything
``strtoll`` reads whole is an integer (``0x1f``, ``010`` octal), anything ``strtod`` reads whole
is a double (``1e3``, ``.5``, ``.inf``, ``nan``), else a string (``null`` and ``~`` too). A
sequence must hold scalars of one type. Mappings under ``ros__parameters`` are flattened with
``.``; keys above it name the node, joined with ``/``.

Matching follows rclpy: a node entry applies to a node when its name, made absolute, matches
the node's fully qualified name as a regular expression in which ``/*`` stands for one
namespace token and ``/**`` for any number. Entries are kept in order of first appearance,
a repeated entry or parameter is overwritten in place, and later entries win.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
import math
from pathlib import Path
import re
from typing import Any, NamedTuple, Union

import yaml

from worm_dds.errors import NameValidationError, ParameterError
from worm_dds.names import validate_namespace, validate_node_name


__all__ = [
    'ParameterValue', 'ParamOverride', 'ParamFile', 'PARAMS_KEY',
    'parse_yaml_value', 'parse_params_yaml', 'node_name_matches', 'load_params_file',
    'parameter_overrides',
]

ParameterValue = Union[bool, int, float, str, list[bool], list[int], list[float], list[str]]
PARAMS_KEY = 'ros__parameters'

_TRUE = {'Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'}
_FALSE = {'N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'}
_SPECIAL_FLOATS = {'.nan', '.NaN', '.NAN', '.inf', '.Inf', '.INF', '+.inf', '+.Inf', '+.INF',
                   '-.inf', '-.Inf', '-.INF'}
_INT = re.compile(r'\s*[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
_FLOAT = re.compile(r'\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?'
                    r'|\s*[+-]?(inf|infinity|nan)', re.IGNORECASE)
_HEX_FLOAT = re.compile(r'\s*[+-]?0[xX]([0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)'
                        r'([pP][+-]?\d+)?')
_STR_TAG = 'tag:yaml.org,2002:str'
_PLAIN = '!worm-plain'
_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}


class ParamOverride(NamedTuple):
    """A ``-p [node:]name:=value`` rule; ``node`` None means every node (``/**``)."""

    node: str | None
    name: str
    value: ParameterValue


@dataclass(frozen=True)
class ParamFile:
    """A ``--params-file PATH`` argument."""

    path: str


class _Loader(yaml.SafeLoader):
    """Composer that keeps plain scalars untyped and refuses aliases, like rcl."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            # types-PyYAML leaves the loader's peek_event and resolve untyped.
            line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
            raise ParameterError(f'Will not support aliasing at line {line}')
        return super().compose_node(parent, index)

    def resolve(self, kind: Any, value: Any, implicit: Any) -> Any:
        if kind is yaml.ScalarNode and implicit[0]:
            return _PLAIN
        return super().resolve(kind, value, implicit)  # type: ignore[no-untyped-call]


def _to_int(text: str) -> int | None:
    if not _INT.fullmatch(text):
        return None
    value = int(text.strip(), 0) if not re.fullmatch(r'\s*[+-]?0[0-7]+', text) else int(
        text.strip(), 8)
    return value if -2**63 <= value < 2**63 else None


def _to_float(text: str) -> float | None:
    if text in _SPECIAL_FLOATS:
        return float(text.replace('.', ''))
    if _HEX_FLOAT.fullmatch(text):
        return float.fromhex(text.strip())
    if not _FLOAT.fullmatch(text):
        return None
    value = float(text)
    if math.isinf(value) and 'inf' not in text.lower():
        return None  # strtod overflow: ERANGE, rcl falls back to a string
    return value


def _typed_scalar(node: yaml.ScalarNode) -> ParameterValue:
    text = str(node.value)
    if node.tag == _STR_TAG or node.style in ("'", '"'):
        return text
    if not text:
        raise ParameterError(f'No value at line {node.start_mark.line + 1}')
    if text in _TRUE or text in _FALSE:
        return text in _TRUE
    as_int = _to_int(text)
    if as_int is not None:
        return as_int
    as_float = _to_float(text)
    return text if as_float is None else as_float


def _typed_value(node: yaml.Node) -> ParameterValue:
    if isinstance(node, yaml.ScalarNode):
        return _typed_scalar(node)
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        raise ParameterError(f'a mapping is not a parameter value (line {line})')
    items = []
    for item in node.value:
        if not isinstance(item, yaml.ScalarNode):
            raise ParameterError(f'Sequences can only hold scalars (line {line})')
        items.append(_typed_scalar(item))
    if not items:
        raise ParameterError(f'an empty sequence has no parameter type (line {line})')
    first = type(items[0])
    for item, item_node in zip(items, node.value, strict=True):
        if type(item) is not first:
            raise ParameterError(
                f"Sequence should be of same type. Value type '{_TYPE_NAMES[type(item)]}' do "
                f'not belong at line_num {item_node.start_mark.line + 1}')
    return items  # type: ignore[return-value]


def _compose(text: str) -> yaml.Node | None:
    try:
        return yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as err:
        raise ParameterError(f'malformed YAML: {err}') from err


def parse_yaml_value(text: str) -> ParameterValue:
    """Type the value of a ``-p name:=value`` rule; raise ParameterError if it has none."""
    node = _compose(text) if text else None
    if node is None:
        raise ParameterError(f'no parameter value in {text!r}')
    return _typed_value(node)


def _validate_node_key(key: str) -> None:
    """``_validate_name`` of rcl_yaml_param_parser: namespaces and node names, wildcards ok."""
    if key in ('/**', '/*'):
        return
    namespace, _, node = key.rpartition('/')
    if namespace:
        for part in namespace.lstrip('/').split('/'):
            if not part:
                raise ParameterError(f'{key} contains repeated forward slash')
            if part not in ('*', '**'):
                validate_namespace('/' + part)
    if node not in ('*', '**'):
        validate_node_name(node)


def _flatten(node: yaml.Node, prefix: str, out: dict[str, ParameterValue]) -> None:
    assert isinstance(node, yaml.MappingNode)
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode) or not key_node.value:
            raise ParameterError(f'No key at line {key_node.start_mark.line + 1}')
        name = f'{prefix}.{key_node.value}' if prefix else str(key_node.value)
        try:
            if isinstance(value_node, yaml.MappingNode):
                _flatten(value_node, name, out)
            else:
                out[name] = _typed_value(value_node)
        except ParameterError as err:
            if str(err).startswith('parameter '):
                raise
            raise ParameterError(f"parameter '{name}': {err}") from None


def _walk_nodes(node: yaml.Node, prefix: str,
                entries: dict[str, dict[str, ParameterValue]]) -> None:
    if not isinstance(node, yaml.MappingNode):
        line = node.start_mark.line + 1
        raise ParameterError(f'Cannot have a value before {PARAMS_KEY} at line {line}')
    for key_node, value_node in node.value:
        key = str(key_node.value)
        if not isinstance(key_node, yaml.ScalarNode) or not key:
            raise ParameterError(f'No key at line {key_node.start_mark.line + 1}')
        if not key.startswith(PARAMS_KEY):
            joined = key if not prefix else prefix + ('' if prefix.endswith('/') else '/') + key
            _walk_nodes(value_node, joined, entries)
            continue
        if not prefix:
            line = key_node.start_mark.line + 1
            raise ParameterError(f'There are no node names before {PARAMS_KEY} at line {line}')
        try:
            _validate_node_key(prefix)
        except NameValidationError as err:
            raise ParameterError(f"node '{prefix}': {err}") from None
        params = entries.setdefault(prefix, {})
        if isinstance(value_node, yaml.MappingNode):
            try:
                _flatten(value_node, '', params)
            except ParameterError as err:
                raise ParameterError(f"node '{prefix}': {err}") from None
        elif not (isinstance(value_node, yaml.ScalarNode) and value_node.value == ''):
            raise ParameterError(f"node '{prefix}': {PARAMS_KEY} must be a mapping")


def parse_params_yaml(text: str, source: str = '<string>') -> dict[str, dict[str, ParameterValue]]:
    """
    Node entries of a parameter YAML text, in order of first appearance.

    Keys are the node names as written (``/**``, ``worm/planner``…); raises ParameterError
    naming ``source`` if the text is not a valid parameter file.
    """
    entries: dict[str, dict[str, ParameterValue]] = {}
    try:
        root = _compose(text)
        if root is not None:
            _walk_nodes(root, '', entries)
    except ParameterError as err:
        raise ParameterError(f'{source}: {err}') from None
    return entries


def node_name_matches(pattern: str, node_fqn: str) -> bool:
    """Whether a parameter-file node name (``/**``, ``/*/planner``, ``planner``) fits a node."""
    if not pattern.startswith('/'):
        pattern = '/' + pattern
    regex = pattern.replace('/*', '(/[A-Za-z0-9_]+)')
    return re.fullmatch(regex, node_fqn) is not None


def load_params_file(path: str | Path, node_fqn: str) -> dict[str, ParameterValue]:
    """Parameters the file at ``path`` gives node ``node_fqn``; later entries win."""
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as err:
        raise ParameterError(f'cannot read parameter file {str(path)!r}: {err}') from err
    result: dict[str, ParameterValue] = {}
    for pattern, params in parse_params_yaml(text, str(path)).items():
        if node_name_matches(pattern, node_fqn):
            result.update(params)
    return result


def parameter_overrides(param_sources: Iterable[ParamOverride | ParamFile],
                        node_fqn: str) -> dict[str, ParameterValue]:
    """
    Parameter overrides command-line sources give node ``node_fqn``, as rclpy computes them.

    ``param_sources`` is ``RosArgs.param_sources``: files and ``-p`` rules in command-line
    order, sharing one table. ``-p name:=v`` is an entry of ``/**``, ``-p node:name:=v`` one of
    ``/node``; an entry keeps the place of its first appearance, so ``-p`` beats a file that
    comes before it, or that only sets the same key in an entry listed earlier.
    """
    table: dict[str, dict[str, ParameterValue]] = {}
    for source in param_sources:
        if isinstance(source, ParamFile):
            try:
                text = Path(source.path).read_text(encoding='utf-8')
            except OSError as err:
                raise ParameterError(
                    f'cannot read parameter file {source.path!r}: {err}') from err
            for pattern, params in parse_params_yaml(text, source.path).items():
                table.setdefault(pattern, {}).update(params)
        else:
            table.setdefault(source.node or '/**', {})[source.name] = source.value
    result: dict[str, ParameterValue] = {}
    for pattern, params in table.items():
        if node_name_matches(pattern, node_fqn):
            result.update(params)
    return result
