"""
The view node's parameter table and how its values become a validated config (no ROS import).

:data:`PARAMETERS` declares one row per :class:`~worm_view.config.ViewConfig` field, its default
from the dataclass, its description from :data:`DESCRIPTIONS`. All are read-only: a server that
changed its port or allowlist under connected clients would surprise them; restart the view.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from worm_common.parameters import specs_for
from worm_view.config import ViewConfig
from worm_view.errors import ViewParameterError


__all__ = ['DESCRIPTIONS', 'PARAMETERS', 'config_from']

DESCRIPTIONS = {
    'host': 'address the WebSocket server binds to (127.0.0.1: this machine only)',
    'port': 'WebSocket port, 0..65535 (0: any free port; the log says which)',
    'namespace': 'namespace of the relative topic names below',
    'topics': 'topics served, each advertised once it has a publisher (relative: under namespace)',
    'allow_publish': 'topics a client may publish to, as name or name=pkg/msg/Type (relative: '
                     'under namespace); anything else is refused and logged',
    'twin_offset': "the twin's frames beside the robot's along y in the 3D scene [m]",
    'max_client_message': 'largest message a client may publish [bytes]',
    'backlog': 'messages queued per client; a slow client loses the oldest',
    'discovery_period': 'how often the graph is looked at for new publishers [s]',
}
PARAMETERS = specs_for(ViewConfig(), DESCRIPTIONS, read_only=tuple(DESCRIPTIONS),
                       ranges={'port': (0, 65535)})


def config_from(values: Mapping[str, Any]) -> ViewConfig:
    """A validated config from parameter values; ViewParameterError names the bad value."""
    given = {f.name: values[f.name] for f in fields(ViewConfig) if f.name in values}
    try:
        return ViewConfig(**given)
    except TypeError as err:
        raise ViewParameterError(f'bad view parameter: {err}') from err
