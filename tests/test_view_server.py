"""
The view's WebSocket server without ROS, through a client written from the Foxglove protocol spec.

``FoxgloveClient`` speaks the ``foxglove.sdk.v1`` subprotocol (JSON ops as text frames, binary
frames with a 1-byte opcode, little-endian fields); ``tests/test_view.py`` uses it against the
node. Here the server runs on the real foxglove SDK with a recording logger and forwarder.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import ExitStack
import json
import socket
import struct
import threading
import time
from typing import Any

import numpy as np
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from worm_dds.typestore import typestore
from worm_view.assets import AssetStore, URDF_URI
from worm_view.errors import PortInUseError
from worm_view.schemas import definition
from worm_view.server import ClientCommand, CommandGate, ServerSettings, ViewServer
from worm_view.topics import Allowlist


SUBPROTOCOL = 'foxglove.sdk.v1'
URDF = b'<?xml version="1.0"?><robot name="worm"/>'


class FoxgloveClient:
    """A minimal Foxglove WebSocket client (spec: ws-protocol docs/spec.md, sdk.v1)."""

    def __init__(self, url: str, subprotocol: str = SUBPROTOCOL) -> None:
        self._stack = ExitStack()
        self.ws = self._stack.enter_context(
            connect(url, subprotocols=[subprotocol], max_size=None, open_timeout=10))
        self.server_info: dict[str, Any] | None = None
        self.channels: dict[str, dict[str, Any]] = {}
        self.statuses: list[dict[str, Any]] = []
        self.data: list[tuple[int, int, bytes]] = []
        self.assets: dict[int, tuple[int, str, bytes]] = {}
        self._ids = iter(range(1, 1 << 30))
        self._subscribed: dict[int, int] = {}

    def close(self) -> None:
        self._stack.close()

    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            msg = json.loads(frame)
            op = msg['op']
            if op == 'serverInfo':
                self.server_info = msg
            elif op == 'advertise':
                self.channels.update({c['topic']: c for c in msg['channels']})
            elif op == 'unadvertise':
                gone = set(msg['channelIds'])
                self.channels = {t: c for t, c in self.channels.items() if c['id'] not in gone}
            elif op == 'status':
                self.statuses.append(msg)
                self._resubscribe(msg)
            return
        if frame[0] == 0x01:   # messageData: subscription id u32, log time u64, payload
            sub, log_time = struct.unpack_from('<IQ', frame, 1)
            self.data.append((sub, log_time, bytes(frame[13:])))
        elif frame[0] == 0x04:  # fetchAssetResponse: request id u32, status u8, error, data
            request, status, size = struct.unpack_from('<IBI', frame, 1)
            error = frame[10:10 + size].decode()
            self.assets[request] = (status, error, bytes(frame[10 + size:]))

    def pump(self, until: Callable[[], object], timeout: float = 10.0, what: str = '') -> None:
        """Handle frames until ``until()`` holds; AssertionError after ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while not until():
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f'timed out waiting for {what or until}')
            try:
                self._handle(self.ws.recv(timeout=min(left, 0.5)))
            except TimeoutError:
                pass

    def subscribe(self, topic: str) -> int:
        sub = next(self._ids)
        self._subscribed[sub] = self.channels[topic]['id']
        self._send_subscribe(sub)
        return sub

    def _send_subscribe(self, sub: int) -> None:
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': sub, 'channelId': self._subscribed[sub]}]}))

    def _resubscribe(self, status: dict[str, Any]) -> None:
        # The SDK (0.30.3) sends a new channel's advertise to the client before it can
        # subscribe to it: a subscription sent at once may meet 'Unknown channel ID'. Again.
        for sub, channel in self._subscribed.items():
            if status.get('message') == f'Unknown channel ID: {channel}':
                self._send_subscribe(sub)

    def payloads(self, sub: int) -> list[bytes]:
        return [p for s, _, p in self.data if s == sub]

    def advertise(self, topic: str, schema_name: str, encoding: str = 'cdr') -> int:
        channel = next(self._ids)
        self.ws.send(json.dumps({'op': 'advertise', 'channels': [
            {'id': channel, 'topic': topic, 'encoding': encoding, 'schemaName': schema_name}]}))
        return channel

    def publish(self, channel: int, payload: bytes) -> None:
        self.ws.send(struct.pack('<BI', 0x01, channel) + payload)

    def fetch_asset(self, uri: str, timeout: float = 10.0) -> tuple[int, str, bytes]:
        request = next(self._ids)
        self.ws.send(json.dumps({'op': 'fetchAsset', 'uri': uri, 'requestId': request}))
        self.pump(lambda: request in self.assets, timeout, f'asset {uri}')
        return self.assets[request]


def gait_command_cdr(cycles: int = 2, action: int = 1) -> bytes:
    store = typestore()
    cls = store.types['worm_msgs/msg/GaitCommand']
    header = store.types['std_msgs/msg/Header'](
        stamp=store.types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id='')
    msg = cls(header=header, action=action, step_length=0.02, phase_time=0.4, cycles=cycles,
              direction=1, stop_distance=0.0)
    return bytes(store.serialize_cdr(msg, 'worm_msgs/msg/GaitCommand'))


class Lines:
    """A logger that keeps its lines and lets a test wait for one."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self._changed = threading.Condition()

    def _add(self, line: str) -> None:
        with self._changed:
            self.lines.append(line)
            self._changed.notify_all()

    def info(self, message: str) -> None:
        self._add(f'INFO {message}')

    def warning(self, message: str) -> None:
        self._add(f'WARN {message}')

    def wait_for(self, text: str, timeout: float = 10.0) -> str:
        with self._changed:
            found = self._changed.wait_for(
                lambda: next((line for line in self.lines if text in line), None), timeout)
        assert found, f'no log line with {text!r} in {self.lines}'
        return str(found)


@pytest.fixture
def served() -> Any:
    lines = Lines()
    forwarded: list[ClientCommand] = []
    got = threading.Event()

    def forward(command: ClientCommand) -> None:
        forwarded.append(command)
        got.set()
    gate = CommandGate(Allowlist(('gait/command',), '/worm'), max_bytes=512)
    server = ViewServer(ServerSettings(port=0, backlog=16), AssetStore({URDF_URI: URDF}), gate,
                        forward, lines)
    yield server, lines, forwarded, got
    server.close()


def client_of(server: ViewServer) -> FoxgloveClient:
    client = FoxgloveClient(server.url)
    client.pump(lambda: client.server_info is not None, what='serverInfo')
    return client


def test_server_info_names_publish_and_asset_capabilities_and_cdr(served) -> None:
    server, *_ = served
    client = client_of(server)
    assert set(client.server_info['capabilities']) >= {'clientPublish', 'assets'}
    assert client.server_info['supportedEncodings'] == ['cdr']
    assert server.app_url().startswith('https://app.foxglove.dev')
    assert server.url == f'ws://127.0.0.1:{server.port}'
    client.close()


def test_a_channel_carries_its_ros2msg_schema_and_the_cdr_bytes_unchanged(served) -> None:
    server, *_ = served
    channel = server.channel('/worm/joint_states', 'sensor_msgs/msg/JointState',
                             definition('sensor_msgs/msg/JointState'))
    client = client_of(server)
    client.pump(lambda: '/worm/joint_states' in client.channels, what='advertise')
    advertised = client.channels['/worm/joint_states']
    assert advertised['encoding'] == 'cdr'
    assert advertised['schemaEncoding'] == 'ros2msg'
    assert advertised['schemaName'] == 'sensor_msgs/msg/JointState'
    assert 'MSG: std_msgs/Header' in advertised['schema']
    sub = client.subscribe('/worm/joint_states')
    store = typestore()
    msg = store.types['sensor_msgs/msg/JointState'](
        header=store.types['std_msgs/msg/Header'](
            stamp=store.types['builtin_interfaces/msg/Time'](sec=3, nanosec=4), frame_id='x'),
        name=['joint_1'], position=np.array([0.25]), velocity=np.array([]),
        effort=np.array([]))
    data = bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    # the subscription reaches the server asynchronously: log until a message arrives
    client.pump(lambda: channel.log(data, log_time=123) or client.payloads(sub), what='data')
    assert client.payloads(sub)[0] == data
    assert store.deserialize_cdr(client.payloads(sub)[0],
                                 'sensor_msgs/msg/JointState').position[0] == 0.25
    client.close()


def test_fetch_asset_returns_the_urdf_and_refuses_any_other_uri(served) -> None:
    server, lines, *_ = served
    client = client_of(server)
    assert client.fetch_asset(URDF_URI) == (0, '', URDF)
    status, error, data = client.fetch_asset('package://worm_sim/../../../etc/passwd')
    assert status == 1 and data == b'' and error
    lines.wait_for("fetchAsset of 'package://worm_sim/../../../etc/passwd'")
    client.close()


def test_a_publish_to_gait_command_is_forwarded_as_sent(served) -> None:
    server, lines, forwarded, got = served
    client = client_of(server)
    channel = client.advertise('/worm/gait/command', 'worm_msgs/msg/GaitCommand')
    lines.wait_for('may publish to /worm/gait/command')
    data = gait_command_cdr()
    client.publish(channel, data)
    assert got.wait(10)
    assert forwarded == [ClientCommand('/worm/gait/command', 'worm_msgs/msg/GaitCommand', data)]
    client.close()


@pytest.mark.parametrize('topic, schema, encoding, reason', [
    ('/worm/joint_commands', 'sensor_msgs/msg/JointState', 'cdr', 'not on the publish allowlist'),
    ('/worm/gait/command', 'sensor_msgs/msg/JointState', 'cdr', 'carries worm_msgs/msg/Gait'),
    ('/worm/gait/command', 'worm_msgs/msg/GaitCommand', 'json', "encoding 'json' refused"),
])
def test_a_channel_off_the_allowlist_is_refused_and_its_messages_dropped(
        served, topic, schema, encoding, reason) -> None:
    server, lines, forwarded, got = served
    client = client_of(server)
    channel = client.advertise(topic, schema, encoding)
    lines.wait_for(reason)
    client.publish(channel, gait_command_cdr())
    lines.wait_for(f'a message to {topic}, which is not allowed')
    assert forwarded == []
    client.close()


@pytest.mark.parametrize('payload, reason', [
    (gait_command_cdr() + b'\0' * 600, 'over the 512-byte limit'),
    (b'\x00\x01\x00\x00\x01', 'not a valid worm_msgs/msg/GaitCommand'),
    (b'\x07\x07', 'shorter than the CDR encapsulation header'),
])
def test_an_oversized_or_malformed_command_is_refused_and_the_client_stays(
        served, payload, reason) -> None:
    server, lines, forwarded, got = served
    client = client_of(server)
    channel = client.advertise('/worm/gait/command', 'worm_msgs/msg/GaitCommand')
    lines.wait_for('may publish to /worm/gait/command')
    client.publish(channel, payload)
    lines.wait_for(reason)
    client.publish(channel, gait_command_cdr())   # the same connection still works
    assert got.wait(10) and len(forwarded) == 1
    client.close()


def test_malformed_frames_and_unknown_ids_are_logged_and_the_server_serves_on(served) -> None:
    server, lines, forwarded, _ = served
    server.channel('/worm/range', 'sensor_msgs/msg/Range', definition('sensor_msgs/msg/Range'))
    client = client_of(server)
    client.ws.send('{not json')
    client.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [{'id': 1, 'channelId': 999}]}))
    client.ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [4242]}))
    client.ws.send(b'\x09\x00')
    client.publish(77, b'\x00\x01\x00\x00')      # a client channel never advertised
    lines.wait_for('Invalid message')
    lines.wait_for('unknown channel: 999')
    lines.wait_for('unknown channel: 77')
    client.pump(lambda: len(client.statuses) >= 2, what='status errors')
    assert forwarded == []
    again = client_of(server)       # a new client is served as before
    again.pump(lambda: '/worm/range' in again.channels, what='advertise')
    again.close()
    client.close()


def test_a_client_that_connects_and_vanishes_leaves_the_server_up(served) -> None:
    server, lines, *_ = served
    for _ in range(3):
        raw = socket.create_connection(('127.0.0.1', server.port), timeout=5)
        raw.sendall(b'GET / HTTP/1.1\r\nHost: x\r\n')    # a handshake cut short
        raw.close()
    gone = client_of(server)
    gone.ws.socket.shutdown(socket.SHUT_RDWR)      # vanish without a close frame
    gone.ws.socket.close()
    client = client_of(server)
    assert client.fetch_asset(URDF_URI)[2] == URDF
    client.close()


def test_the_old_subprotocol_is_refused_with_http_400(served) -> None:
    server, *_ = served
    with pytest.raises(InvalidStatus, match='400'):
        FoxgloveClient(server.url, 'foxglove.websocket.v1')


def test_a_port_in_use_is_one_error_naming_it() -> None:
    taken = socket.socket()
    taken.bind(('127.0.0.1', 0))
    taken.listen()
    port = taken.getsockname()[1]
    gate = CommandGate(Allowlist((), '/worm'), 512)
    with pytest.raises(PortInUseError, match=f'^port {port} on 127.0.0.1 is in use'):
        ViewServer(ServerSettings(port=port), AssetStore({}), gate, lambda c: None, Lines())
    taken.close()


def test_a_stalled_client_loses_messages_and_never_slows_the_sender(served) -> None:
    server, *_ = served
    channel = server.channel('/worm/joint_states', 'sensor_msgs/msg/JointState',
                             definition('sensor_msgs/msg/JointState'))
    stalled = client_of(server)
    stalled.pump(lambda: '/worm/joint_states' in stalled.channels, what='advertise')
    stalled_sub = stalled.subscribe('/worm/joint_states')
    live = client_of(server)
    live.pump(lambda: '/worm/joint_states' in live.channels, what='advertise')
    live_sub = live.subscribe('/worm/joint_states')
    live.pump(lambda: channel.log(b'\0' * 8, log_time=1) or live.payloads(live_sub),
              what='first message')
    stalled.pump(lambda: stalled.payloads(stalled_sub), what='first message, stalled')
    # the stalled client reads nothing from now on: 20 MB through its socket and queue
    block = b'\x00\x01\x00\x00' + b'\x55' * 100_000
    start = time.monotonic()
    for i in range(200):
        channel.log(block[:-4] + struct.pack('<I', i), log_time=i + 10)
    spent = time.monotonic() - start
    assert spent < 2.0, f'200 logs took {spent:.2f} s: the sender waited for a client'
    last = struct.pack('<I', 199)
    live.pump(lambda: any(p.endswith(last) for p in live.payloads(live_sub)), timeout=20,
              what='the last message at the live client')
    stalled.pump(lambda: any(p.endswith(last) for p in stalled.payloads(stalled_sub)),
                 timeout=20, what='the last message at the stalled client')
    # the stalled client's queue (backlog 16) dropped most of what it could not take
    assert len(stalled.payloads(stalled_sub)) < 150
    live.close()
    stalled.close()
