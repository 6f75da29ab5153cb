"""
Which topics the view serves and which a browser may publish to (pure: no ROS, no server).

Names follow ROS 2's rules for the subset we need: a relative name (``joint_states``) lives under
the view's ``namespace`` (default ``/worm``), an absolute one (``/tf``) stays as it is.
:class:`Allowlist` is the one rule for client publishing: a topic not on it is refused, and so
is a message whose declared type is not the topic's.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import re

from worm_view.errors import ViewParameterError


__all__ = ['Allowlist', 'COMMAND_TYPES', 'DEFAULT_ALLOW', 'DEFAULT_TOPICS', 'check_topic_name',
           'resolve']

#: The robot's topics, as the scenarios publish them (relative ones under the namespace).
DEFAULT_TOPICS = ('joint_states', 'twin/joint_states', 'joint_commands', 'joint_setpoints',
                  'range', 'odom', 'twin/odom', '/tf', '/diagnostics', 'gait/status',
                  'controller/state', 'twin/divergence', 'servo_states')
#: What a browser may publish to by default: the gait's commands, nothing that moves a joint.
DEFAULT_ALLOW = ('gait/command',)
#: Types of the command topics the view knows without asking the graph.
COMMAND_TYPES = {'gait/command': 'worm_msgs/msg/GaitCommand'}

_NAME = re.compile(r'^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
_TYPE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*/msg/[A-Za-z_][A-Za-z0-9_]*$')


def check_topic_name(name: str, what: str = 'topic') -> str:
    """``name`` if it is a valid ROS 2 topic name (``~`` and substitutions excluded)."""
    if not _NAME.match(name):
        raise ViewParameterError(f'{what} {name!r} is not a valid ROS 2 topic name')
    return name


def resolve(name: str, namespace: str) -> str:
    """The absolute name of ``name`` under ``namespace`` (absolute names stay)."""
    check_topic_name(name)
    if name.startswith('/'):
        return name
    return f'{namespace.rstrip("/")}/{name}'


class Allowlist:
    """
    The topics a client may publish to, each with its message type (or None: ask the graph).

    Entries are ``name`` or ``name=pkg/msg/Type``; a relative name is under ``namespace``.
    :meth:`check` says why a client channel is refused, or None if it may publish.
    """

    def __init__(self, entries: Iterable[str], namespace: str,
                 graph_type: Callable[[str], str | None] = lambda topic: None) -> None:
        self._types: dict[str, str | None] = {}
        self._graph_type = graph_type
        for entry in entries:
            name, _, type_name = entry.partition('=')
            if type_name and not _TYPE.match(type_name):
                raise ViewParameterError(f'allow_publish entry {entry!r}: {type_name!r} is not '
                                         'a message type (pkg/msg/Name)')
            self._types[resolve(name, namespace)] = type_name or COMMAND_TYPES.get(name)

    @property
    def topics(self) -> tuple[str, ...]:
        """The absolute names a client may publish to."""
        return tuple(self._types)

    def type_of(self, topic: str) -> str | None:
        """The type a message on allowed ``topic`` must have (None: not known yet)."""
        known = self._types.get(topic)
        return known if known is not None else self._graph_type(topic)

    def check(self, topic: str, encoding: str, schema_name: str) -> str | None:
        """Why a client may not publish ``schema_name`` in ``encoding`` to ``topic``, or None."""
        if topic not in self._types:
            allowed = ', '.join(self._types) or 'none'
            return f'topic {topic!r} is not on the publish allowlist (allowed: {allowed})'
        if encoding != 'cdr':
            return f'{topic}: encoding {encoding!r} refused; only cdr is accepted'
        expected = self.type_of(topic)
        if expected is None:
            return f'{topic}: its message type is unknown (no node uses it yet)'
        if _normal(schema_name) != expected:
            return f'{topic}: schema {schema_name!r} refused; the topic carries {expected}'
        return None


def _normal(type_name: str) -> str:
    """``pkg/Name`` as ``pkg/msg/Name`` (Foxglove may send either)."""
    parts = type_name.split('/')
    return f'{parts[0]}/msg/{parts[1]}' if len(parts) == 2 else type_name
