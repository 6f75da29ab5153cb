"""
ROS 2 name validation, expansion and remapping, as rmw, rcl and rclpy do it.

The validators follow ``rmw_validate_full_topic_name``, ``rmw_validate_node_name``,
``rmw_validate_namespace`` and ``rcl_validate_topic_name`` check for check and message for
message; an invalid name raises :class:`~worm_common.errors.NameValidationError` whose message
has rclpy's form (reason, index and a caret under the offending character).

Expansion follows ``rcl_expand_topic_name`` (``~`` private names, ``{node}``, ``{ns}`` and
``{namespace}`` substitutions, relative names joined to the namespace); resolution follows
``rcl_resolve_name``: expand, apply the first matching remap rule, validate the result as a
fully qualified name.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
import enum
import re

from worm_dds.errors import NameValidationError


__all__ = [
    'TOPIC_MAX_NAME_LENGTH', 'NODE_NAME_MAX_LENGTH', 'NAMESPACE_MAX_LENGTH',
    'RemapKind', 'Remap',
    'validate_topic_name', 'validate_full_topic_name', 'validate_node_name',
    'validate_namespace', 'normalize_namespace',
    'expand_topic_name', 'resolve_topic_name', 'resolve_service_name', 'resolve_node_identity',
    'fully_qualified_node_name', 'dds_topic_name', 'dds_service_topic_names',
]

TOPIC_MAX_NAME_LENGTH = 255 - 8  # RMW_TOPIC_MAX_NAME_LENGTH: 8 reserved for prefixes ('rt')
NODE_NAME_MAX_LENGTH = 255  # RMW_NODE_NAME_MAX_NAME_LENGTH
NAMESPACE_MAX_LENGTH = TOPIC_MAX_NAME_LENGTH - 2  # RMW_NAMESPACE_MAX_LENGTH: room for '/X'

_SUBSTITUTION = re.compile(r'\{([^{}]*)\}')


class RemapKind(enum.IntFlag):
    """What a remap rule applies to (rcl's ``rcl_remap_type_t`` bitmask)."""

    TOPIC = 1
    SERVICE = 2
    NODENAME = 4
    NAMESPACE = 8


@dataclass(frozen=True)
class Remap:
    """
    One remap rule ``[node:]src:=dst``.

    ``node`` restricts the rule to the node of that (pre-remap) name. ``src`` is ``'__node'``
    or ``'__ns'`` for node-name and namespace rules, else a topic or service name, relative or
    absolute, that is expanded for each node before it is compared.
    """

    node: str | None
    src: str
    dst: str
    kind: RemapKind = RemapKind.TOPIC | RemapKind.SERVICE


def _fail(kind: str, name: str, reason: str, index: int) -> NameValidationError:
    msg = f"Invalid {kind}: {reason} (at index {index}):\n  '{name}'\n   {' ' * index}^"
    return NameValidationError(msg)


def _is_alnum(char: str) -> bool:
    return char.isascii() and char.isalnum()


def _full_name_problem(name: str, what: str) -> tuple[str, int] | None:
    """Checks shared by full topic names and namespaces: (reason suffix, index) or None."""
    if not name:
        return 'must not be empty', 0
    if name[0] != '/':
        return "must be absolute, it must lead with a '/'", 0
    if name[-1] == '/':
        end = "must not end with a '/', unless only a '/'" if what == 'namespace' else (
            "must not end with a '/'")
        return end, len(name) - 1
    for i, char in enumerate(name):
        if not (_is_alnum(char) or char in '_/'):
            return "must not contain characters other than alphanumerics, '_', or '/'", i
    for i in range(len(name) - 1):
        if name[i] == '/' and name[i + 1] == '/':
            return "must not contain repeated '/'", i + 1
        if name[i] == '/' and name[i + 1].isdigit():
            return 'must not have a token that starts with a number', i + 1
    return None


def validate_full_topic_name(name: str) -> None:
    """Raise unless ``name`` is a valid fully qualified topic name (``rmw``'s rules)."""
    problem = _full_name_problem(name, 'topic')
    if problem is not None:
        raise _fail('topic name', name, f'topic name {problem[0]}', problem[1])
    if len(name) > TOPIC_MAX_NAME_LENGTH:
        reason = f"topic length should not exceed '{TOPIC_MAX_NAME_LENGTH}'"
        raise _fail('topic name', name, reason, TOPIC_MAX_NAME_LENGTH - 1)


def validate_namespace(namespace: str) -> None:
    """Raise unless ``namespace`` is a valid absolute node namespace (``/`` is valid)."""
    if namespace == '/':
        return
    problem = _full_name_problem(namespace, 'namespace')
    if problem is not None:
        raise _fail('namespace', namespace, f'namespace {problem[0]}', problem[1])
    if len(namespace) > NAMESPACE_MAX_LENGTH:
        reason = f"namespace should not exceed '{NAMESPACE_MAX_LENGTH}'"
        raise _fail('namespace', namespace, reason, NAMESPACE_MAX_LENGTH - 1)


def validate_node_name(name: str) -> None:
    """Raise unless ``name`` is a valid node name (no namespace part)."""
    if not name:
        raise _fail('node name', name, 'node name must not be empty', 0)
    for i, char in enumerate(name):
        if not (_is_alnum(char) or char == '_'):
            reason = "node name must not contain characters other than alphanumerics or '_'"
            raise _fail('node name', name, reason, i)
    if name[0].isdigit():
        raise _fail('node name', name, 'node name must not start with a number', 0)
    if len(name) > NODE_NAME_MAX_LENGTH:
        reason = f"node name length should not exceed '{NODE_NAME_MAX_LENGTH}'"
        raise _fail('node name', name, reason, NODE_NAME_MAX_LENGTH - 1)


def _braces_problem(name: str) -> tuple[str, int] | None:
    """Character and substitution checks of ``rcl_validate_topic_name``."""
    in_brace = False
    opening = 0
    for i, char in enumerate(name):
        if _is_alnum(char):
            if char.isdigit() and in_brace and i - 1 == opening:
                return 'substitution name must not start with a number', i
        elif char == '_':
            pass
        elif char == '/':
            if in_brace:
                return _SUBST_CHARS, i
        elif char == '~':
            if i != 0:
                return "topic name must not have tilde '~' unless it is the first character", i
        elif char == '{':
            if in_brace:
                return _SUBST_CHARS, i
            in_brace, opening = True, i
        elif char == '}':
            if not in_brace:
                return _UNMATCHED, i
            in_brace = False
        else:
            return (_SUBST_CHARS if in_brace else (
                "topic name must not contain characters other than alphanumerics, '_', '~', "
                "'{', or '}'"), i)
    if in_brace:
        return _UNMATCHED, opening
    return None


_SUBST_CHARS = "substitution name must not contain characters other than alphanumerics or '_'"
_UNMATCHED = "topic name must not have unmatched (unbalanced) curly braces '{}'"


def validate_topic_name(name: str) -> None:
    """Raise unless ``name`` is a valid, possibly relative, topic name (``rcl``'s rules)."""
    kind = 'topic name'
    if not name:
        raise _fail(kind, name, 'topic name must not be empty string', 0)
    if name[0].isdigit():
        raise _fail(kind, name, 'topic name token must not start with a number', 0)
    if name[-1] == '/':
        raise _fail(kind, name, 'topic name must not end with a forward slash', len(name) - 1)
    problem = _braces_problem(name)
    if problem is not None:
        raise _fail(kind, name, problem[0], problem[1])
    for i in range(len(name) - 1):
        if name[i] == '/' and name[i + 1].isdigit():
            raise _fail(kind, name, 'topic name token must not start with a number', i + 1)
        if i == 1 and name[0] == '~' and name[1] != '/':
            reason = "topic name must not have a tilde '~' that is not followed by a forward " \
                "slash '/'"
            raise _fail(kind, name, reason, 1)


def normalize_namespace(namespace: str) -> str:
    """Make a node namespace absolute as ``rcl_node_init`` does: ``''`` → ``/``, ``a`` → ``/a``."""
    if not namespace:
        return '/'
    return namespace if namespace.startswith('/') else '/' + namespace


def expand_topic_name(name: str, node_name: str, namespace: str,
                      substitutions: Mapping[str, str] | None = None) -> str:
    """
    Expand ``name`` to a fully qualified name for node ``node_name`` in ``namespace``.

    Raises NameValidationError if the name, node name or namespace is invalid or a substitution
    is unknown. The result is not validated (``/foo/{ns}`` gives ``/foo//ns``, as in rcl).
    """
    validate_topic_name(name)
    validate_node_name(node_name)
    validate_namespace(namespace)
    if name.startswith('/') and '{' not in name:
        return name
    subs = {'node': node_name, 'ns': namespace, 'namespace': namespace, **(substitutions or {})}
    output = name
    if name.startswith('~'):
        sep = '' if namespace == '/' else '/'
        output = f'{namespace}{sep}{node_name}{name[1:]}'

    def replace(match: re.Match[str]) -> str:
        key = match.group(1)
        if key not in subs:
            raise NameValidationError(f"unknown substitution: {{{key}}} in topic name '{name}'")
        return subs[key]

    output = _SUBSTITUTION.sub(replace, output)
    if not output.startswith('/'):
        output = f'{namespace}{"" if namespace == "/" else "/"}{output}'
    return output


def _first_match(remaps: Iterable[Remap], kind: RemapKind, expanded: str | None,
                 node_name: str, namespace: str) -> Remap | None:
    for rule in remaps:
        if not rule.kind & kind or (rule.node is not None and rule.node != node_name):
            continue
        if kind & (RemapKind.NODENAME | RemapKind.NAMESPACE):
            return rule
        try:
            if expand_topic_name(rule.src, node_name, namespace) == expanded:
                return rule
        except NameValidationError:
            continue
    return None


def _resolve(name: str, node_name: str, namespace: str, remaps: Iterable[Remap],
             kind: RemapKind) -> str:
    expanded = expand_topic_name(name, node_name, namespace)
    rule = _first_match(remaps, kind, expanded, node_name, namespace)
    result = expanded if rule is None else expand_topic_name(rule.dst, node_name, namespace)
    validate_full_topic_name(result)
    return result


def resolve_topic_name(name: str, node_name: str, namespace: str,
                       remaps: Iterable[Remap] = ()) -> str:
    """Expand ``name``, apply the first matching topic remap rule, validate the result."""
    return _resolve(name, node_name, namespace, remaps, RemapKind.TOPIC)


def resolve_service_name(name: str, node_name: str, namespace: str,
                         remaps: Iterable[Remap] = ()) -> str:
    """As :func:`resolve_topic_name`, with service remap rules (``rosservice://`` or bare)."""
    return _resolve(name, node_name, namespace, remaps, RemapKind.SERVICE)


def resolve_node_identity(node_name: str, namespace: str,
                          remaps: Iterable[Remap] = ()) -> tuple[str, str]:
    """
    Final ``(name, namespace)`` of a node, as ``rcl_node_init`` computes them.

    The namespace is made absolute, then the first ``__node`` rule (for all nodes or for
    ``node_name``) renames the node and the first ``__ns`` rule for the new name moves it.
    """
    rules = tuple(remaps)
    namespace = normalize_namespace(namespace)
    validate_node_name(node_name)
    validate_namespace(namespace)
    rule = _first_match(rules, RemapKind.NODENAME, None, node_name, namespace)
    if rule is not None:
        node_name = rule.dst
        validate_node_name(node_name)
    rule = _first_match(rules, RemapKind.NAMESPACE, None, node_name, namespace)
    if rule is not None:
        namespace = rule.dst
        validate_namespace(namespace)
    return node_name, namespace


def fully_qualified_node_name(namespace: str, name: str) -> str:
    """``/ns/name``, or ``/name`` in the root namespace (``rcl_node_get_fully_qualified_name``)."""
    namespace = normalize_namespace(namespace)
    return f'{namespace}{name}' if namespace.endswith('/') else f'{namespace}/{name}'


def dds_topic_name(fully_qualified: str) -> str:
    """DDS topic of a ROS topic: ``rt`` prefix (``rmw_cyclonedds`` / ``rmw_dds_common``)."""
    return 'rt' + fully_qualified


def dds_service_topic_names(fully_qualified: str) -> tuple[str, str]:
    """DDS request and reply topics of a ROS service: ``rq…Request`` and ``rr…Reply``."""
    return f'rq{fully_qualified}Request', f'rr{fully_qualified}Reply'
