"""
Node names given on the command line, checked as node names (not as topic names).

A node name is fully qualified (``/worm/twin``) or relative (``twin``, ``worm/twin``), which is
resolved against the command's namespace, the root one (as ros2cli's ``get_absolute_node_name``
does). The namespace part follows ``rmw_validate_namespace``, the last segment
``rmw_validate_node_name`` (``worm_dds.names``).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from worm_cli.errors import WormError


__all__ = ['NodeNameError', 'absolute_node_name', 'graph_node_names']


class NodeNameError(WormError, ValueError):
    """A command-line argument is not a valid node name (exit 2, as argparse's)."""

    exit_code = 2


def absolute_node_name(text: str, namespace: str = '/') -> str:
    """The fully qualified node name ``text`` means; NodeNameError if it is not a node name."""
    from worm_dds.errors import NameValidationError
    from worm_dds.names import (
        fully_qualified_node_name,
        validate_namespace,
        validate_node_name,
    )
    if text.startswith('/'):
        full = text
    else:
        full = f'{namespace.rstrip("/")}/{text}'
    parent, _, base = full.rpartition('/')
    try:
        validate_namespace(parent or '/')
        validate_node_name(base)
    except NameValidationError as err:
        raise NodeNameError(
            f'{text!r} is not a valid node name ([/namespace/]name, each part alphanumerics '
            f'and _, not starting with a number): {err}') from err
    return fully_qualified_node_name(parent or '/', base)


def graph_node_names(graph: Any, *, exclude: Iterable[str] = ()) -> list[str]:
    """
    Fully qualified names of the nodes ``graph`` (an rclpy-API node) sees, sorted.

    Hidden nodes (a name starting with ``_``, such as the CLI's own) are left out, as
    ``ros2 node list`` leaves them out; so are ``exclude``.
    """
    from worm_dds.names import fully_qualified_node_name
    left_out = set(exclude)
    names = {fully_qualified_node_name(ns, name)
             for name, ns in graph.get_node_names_and_namespaces() if not name.startswith('_')}
    return sorted(names - left_out)
