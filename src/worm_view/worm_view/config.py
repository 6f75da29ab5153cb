"""
The view's configuration: one frozen, validated dataclass (no ROS import).

:class:`ViewConfig` holds what the view node runs with: where the WebSocket server listens, the
namespace and topics it serves, the topics a browser may publish to, and its bounds (largest
client message, messages queued per client). ``__post_init__`` refuses an invalid value with a
ViewParameterError naming it. The node's parameter table is built over its fields
(:mod:`worm_view.view_params`), so a default is written once, here.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from worm_view.errors import ViewParameterError
from worm_view.topics import check_topic_name, DEFAULT_ALLOW, DEFAULT_TOPICS


__all__ = ['ViewConfig']


@dataclass(frozen=True)
class ViewConfig:
    """The view node's parameters; ``__post_init__`` raises ViewParameterError naming one."""

    host: str = '127.0.0.1'
    port: int = 8765
    namespace: str = '/worm'
    topics: tuple[str, ...] = DEFAULT_TOPICS
    allow_publish: tuple[str, ...] = DEFAULT_ALLOW
    twin_offset: float = 0.15
    max_client_message: int = 4096
    backlog: int = 256
    discovery_period: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, 'topics', tuple(self.topics))
        object.__setattr__(self, 'allow_publish', tuple(self.allow_publish))
        if not self.host or any(c.isspace() for c in self.host):
            raise ViewParameterError(f'host {self.host!r} must be a host name or address')
        if not 0 <= self.port <= 65535:
            raise ViewParameterError(f'port {self.port} must be in 0..65535 (0: any free port)')
        if not self.namespace.startswith('/'):
            raise ViewParameterError(f'namespace {self.namespace!r} must start with /')
        check_topic_name(self.namespace.rstrip('/') + '/x', 'namespace')
        if not self.topics:
            raise ViewParameterError('topics names no topic')
        for name in (*self.topics, *self.allow_publish):
            check_topic_name(name, 'topic')
        if not (math.isfinite(self.twin_offset) and abs(self.twin_offset) <= 10.0):
            raise ViewParameterError(f'twin_offset {self.twin_offset} m must be finite, '
                                     '|offset| <= 10')
        if not 64 <= self.max_client_message <= 1 << 20:
            raise ViewParameterError(f'max_client_message {self.max_client_message} bytes must '
                                     'be in 64..1048576')
        if not 1 <= self.backlog <= 100_000:
            raise ViewParameterError(f'backlog {self.backlog} must be in 1..100000 messages')
        if not (math.isfinite(self.discovery_period) and 0.05 <= self.discovery_period <= 10):
            raise ViewParameterError(f'discovery_period {self.discovery_period} s must be in '
                                     '0.05..10')
