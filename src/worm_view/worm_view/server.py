"""
The Foxglove WebSocket server of the view: channels out, guarded commands in (no ROS import).

:class:`ViewServer` wraps the foxglove SDK's server (``foxglove.start_server``, injectable for
tests) in its own ``foxglove.Context``: channels carry ROS 2 CDR exactly as it arrived, each with
its ``ros2msg`` schema; the robot's URDF is served to ``fetchAsset``; the scene's frames go out as
``foxglove.FrameTransforms``. A client may advertise channels (capability ``clientPublish``) but
:class:`CommandGate` passes on only messages to a topic of the allowlist, of that topic's type,
no larger than the bound and that deserialise as the type: anything else is refused and logged,
the client stays connected. Outgoing messages go to a bounded queue per client that drops its
oldest data when full (the SDK's ``message_backlog_size``), so a slow or stalled client loses
messages and never blocks the caller. The SDK's own log lines (a malformed frame, an unknown
channel or subscription id, a client gone) reach the node's log through :class:`SdkLogBridge`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import logging
import time
from typing import Any, Protocol

from worm_common.refusals import RefusalLog
from worm_view.assets import AssetStore
from worm_view.errors import PortInUseError, ViewStartError
from worm_view.scene import Frame
from worm_view.schemas import check_cdr
from worm_view.topics import Allowlist


__all__ = ['ClientCommand', 'CommandGate', 'Logger', 'SdkLogBridge', 'ServerSettings',
           'ViewServer']


class Logger(Protocol):
    """The part of a node's logger the server uses."""

    def info(self, message: str) -> Any:
        """Log ``message`` at INFO."""

    def warning(self, message: str) -> Any:
        """Log ``message`` at WARN."""


@dataclass(frozen=True)
class ClientCommand:
    """A client's message that passed the gate: to publish on ``topic`` as it is."""

    topic: str
    type_name: str
    data: bytes


class CommandGate:
    """
    Which client channels may publish, and whether one message may pass (pure, no I/O).

    A client channel is keyed by (client id, channel id). :meth:`advertise` records it if the
    allowlist accepts its topic, encoding and schema, and returns the refusal otherwise;
    :meth:`message` returns the command to publish or the reason it is refused.
    """

    def __init__(self, allow: Allowlist, max_bytes: int,
                 check: Callable[[str, bytes], str | None] = check_cdr) -> None:
        self._allow = allow
        self._max = max_bytes
        self._check = check
        self._channels: dict[tuple[int, int], tuple[str, str]] = {}
        self._refused: dict[tuple[int, int], str] = {}

    def advertise(self, client: int, channel: int, topic: str, encoding: str,
                  schema_name: str) -> str | None:
        """Record a client channel; the reason it may not publish, or None."""
        reason = self._allow.check(topic, encoding, schema_name)
        key = (client, channel)
        if reason is None:
            self._channels[key] = (topic, str(self._allow.type_of(topic)))
            self._refused.pop(key, None)
        else:
            self._channels.pop(key, None)
            self._refused[key] = topic
        return reason

    def unadvertise(self, client: int, channel: int) -> None:
        """Forget a client channel (unadvertised, or its client gone)."""
        self._channels.pop((client, channel), None)
        self._refused.pop((client, channel), None)

    def message(self, client: int, channel: int, data: bytes) -> ClientCommand | str:
        """The command ``data`` on the client's ``channel`` makes, or why it is refused."""
        key = (client, channel)
        if key not in self._channels:
            if key in self._refused:
                return f'a message to {self._refused[key]}, which is not allowed'
            return f'a message on channel {channel}, which it never advertised'
        topic, type_name = self._channels[key]
        if len(data) > self._max:
            return f'a {len(data)}-byte message to {topic}: over the {self._max}-byte limit'
        reason = self._check(type_name, data)
        if reason is not None:
            return f'a message to {topic}: {reason}'
        return ClientCommand(topic, type_name, data)


class SdkLogBridge(logging.Handler):
    """The foxglove SDK's Python log records as lines of the node's logger (warnings throttled)."""

    def __init__(self, logger: Logger) -> None:
        super().__init__(logging.INFO)
        self._logger = logger
        self._throttle = RefusalLog(prefix='foxglove: ')

    def emit(self, record: logging.LogRecord) -> None:
        """Log INFO records as info, WARNING and above as a (throttled) warning."""
        try:
            text = record.getMessage()
            if record.levelno >= logging.WARNING:
                self._throttle.warn(self._logger, text)
            else:
                self._logger.info(f'foxglove: {text}')
        except Exception:  # a log line must never break the server's thread
            self.handleError(record)

    def attach(self) -> None:
        """Route the ``foxglove`` loggers here (and no longer to the root logger)."""
        sdk = logging.getLogger('foxglove')
        sdk.setLevel(logging.INFO)
        sdk.propagate = False
        sdk.addHandler(self)

    def detach(self) -> None:
        """Stop routing the ``foxglove`` loggers here."""
        logging.getLogger('foxglove').removeHandler(self)


@dataclass(frozen=True)
class ServerSettings:
    """Where the server listens and how much it queues per client."""

    host: str = '127.0.0.1'
    port: int = 8765
    backlog: int = 256
    name: str = 'worm view'


class _Listener:
    """The SDK's ServerListener: client channels through the gate, subscriptions logged."""

    def __init__(self, server: ViewServer) -> None:
        self._server = server

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._server.logger.info(f'client {client.id} subscribed to {channel.topic}')

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        pass

    def on_client_advertise(self, client: Any, channel: Any) -> None:
        reason = self._server.gate.advertise(client.id, channel.id, channel.topic,
                                             channel.encoding, channel.schema_name)
        if reason is None:
            self._server.logger.info(f'client {client.id} may publish to {channel.topic}')
        else:
            self._server.refuse(client.id, reason)

    def on_client_unadvertise(self, client: Any, client_channel_id: int) -> None:
        self._server.gate.unadvertise(client.id, client_channel_id)

    def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
        result = self._server.gate.message(client.id, client_channel_id, bytes(data))
        if isinstance(result, str):
            self._server.refuse(client.id, result)
            return
        try:
            self._server.forward(result)
        except Exception as err:  # the graph's error must not end the server's thread
            self._server.refuse(client.id, f'publishing to {result.topic} failed: {err}')


def _default_start(**kwargs: Any) -> Any:
    import foxglove
    return foxglove.start_server(**kwargs)


class ViewServer:
    """One running WebSocket server; ``close()`` stops it."""

    def __init__(self, settings: ServerSettings, assets: AssetStore, gate: CommandGate,
                 forward: Callable[[ClientCommand], None], logger: Logger,
                 start: Callable[..., Any] = _default_start) -> None:
        import foxglove
        from foxglove.websocket import Capability
        self.settings = settings
        self.gate = gate
        self.forward = forward
        self.logger = logger
        self._refusals = RefusalLog(prefix='refused from client ')
        self._context = foxglove.Context()
        self._bridge = SdkLogBridge(logger)
        self._bridge.attach()
        self._assets = assets
        try:
            self._server = start(
                name=settings.name, host=settings.host, port=settings.port,
                capabilities=[Capability.ClientPublish], server_listener=_Listener(self),
                supported_encodings=['cdr'], asset_handler=self._asset, context=self._context,
                message_backlog_size=settings.backlog)
        except RuntimeError as err:
            self._bridge.detach()
            where = f'{settings.host}:{settings.port}'
            if 'in use' in str(err).lower():
                raise PortInUseError(f'port {settings.port} on {settings.host} is in use (is '
                                     'another view or a foxglove_bridge running?); choose '
                                     'another with port:=N or --port N') from err
            raise ViewStartError(f'cannot serve on {where}: {err}') from err

    @property
    def port(self) -> int:
        """The port it listens on (the one the system chose, for port 0)."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        """``ws://host:port``."""
        host = self.settings.host
        return f'ws://{f"[{host}]" if ":" in host else host}:{self.port}'

    def app_url(self) -> str:
        """The Foxglove web app's link that opens this server."""
        return str(self._server.app_url() or '')

    def _asset(self, uri: str) -> bytes | None:
        data = self._assets.get(uri)
        if data is None:
            self._refusals.warn(self.logger, f'fetchAsset of {uri!r}: not an asset of the view '
                                f'(served: {", ".join(self._assets.uris)})')
        return data

    def refuse(self, client: int, reason: str) -> None:
        """Log a refused client input (the first of each reason at once, then throttled)."""
        self._refusals.warn(self.logger, f'{client}: {reason}')

    def channel(self, topic: str, type_name: str, definition: str) -> Any:
        """A channel of ROS 2 CDR messages of ``type_name`` (``log(data, log_time=ns)``)."""
        import foxglove
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=definition.encode('utf-8'))
        return foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                context=self._context)

    def frames_channel(self, topic: str) -> Any:
        """A channel of ``foxglove.FrameTransforms``."""
        from foxglove.channels import FrameTransformsChannel
        return FrameTransformsChannel(topic, context=self._context)

    def close(self) -> None:
        """Stop the server (clients are disconnected) and its log routing."""
        self._server.stop()
        self._bridge.detach()


def log_frames(channel: Any, frames: Sequence[Frame], stamp_ns: int) -> None:
    """Send ``frames`` at ``stamp_ns`` on a :meth:`ViewServer.frames_channel`."""
    from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3
    stamp = Timestamp(stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000)
    channel.log(FrameTransforms(transforms=[
        FrameTransform(timestamp=stamp, parent_frame_id=f.parent, child_frame_id=f.child,
                       translation=Vector3(x=f.translation[0], y=f.translation[1],
                                           z=f.translation[2]),
                       rotation=Quaternion(x=f.rotation[0], y=f.rotation[1], z=f.rotation[2],
                                           w=f.rotation[3]))
        for f in frames]), log_time=time.time_ns())
