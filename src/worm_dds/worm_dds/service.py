"""
Services as rmw_cyclonedds carries them.

Topics ``rq<name>Request`` / ``rr<name>Reply``, whose payload starts with the request header
``{uint64 client_guid; int64 sequence_number}``.

Only rmw_cyclonedds_cpp peers understand this layout (Fast DDS carries the header out of band),
so services on this backend talk to our processes and to ROS 2 nodes on Cyclone DDS.
"""

from __future__ import annotations

import itertools
import random
import threading
import time
from typing import Any, Callable

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from worm_dds.private import RawReader
from worm_dds.qos import qos_profile_services_default, to_cyclone
from worm_dds.typesupport import service_wire_class, type_hash


__all__ = ['Client', 'Service']

_ANY = SampleState.Any | ViewState.Any | InstanceState.Any
_NEW = SampleState.NotRead | ViewState.Any | InstanceState.Any


_ids = itertools.count(1)


def _service_id(context: Any) -> str:
    """A client/service id as rmw_cyclonedds writes it: participant prefix and a counter."""
    raw = context.participant.get_guid().bytes[:12] + next(_ids).to_bytes(4, 'big')
    return f'{raw[0]:02x}' + ''.join(f'.{b:x}' for b in raw[1:])


def _endpoints(context: Any, srv_type: str, name: str, *, server: bool) -> tuple[Any, Any, Any]:
    request_cls = service_wire_class(f'{srv_type}_Request')
    response_cls = service_wire_class(f'{srv_type}_Response')
    participant = context.participant
    with context._lock:
        request_topic = Topic(participant, f'rq{name}Request', request_cls)
        reply_topic = Topic(participant, f'rr{name}Reply', response_cls)
    # USER_DATA as rmw: the service's (or client's) id, then the message's type hash.
    tag = f'{"serviceid" if server else "clientid"}={_service_id(context)};'
    hashes = {kind: type_hash(f'{srv_type}_{kind}') for kind in ('Request', 'Response')}
    profile = qos_profile_services_default
    if server:
        reader = DataReader(participant, request_topic, qos=to_cyclone(
            profile, hashes['Request'], user_data=tag))
        writer = DataWriter(participant, reply_topic, qos=to_cyclone(
            profile, hashes['Response'], writer=True, user_data=tag))
    else:
        reader = DataReader(participant, reply_topic, qos=to_cyclone(
            profile, hashes['Response'], user_data=tag))
        writer = DataWriter(participant, request_topic, qos=to_cyclone(
            profile, hashes['Request'], writer=True, user_data=tag))
    return reader, writer, response_cls if server else request_cls


class Service:
    """Answers requests of ``srv_type`` (e.g. ``rcl_interfaces/srv/SetParameters``) on ``name``."""

    def __init__(self, context: Any, srv_type: str, name: str,
                 handler: Callable[[Any, Any], Any]) -> None:
        self.srv_type = srv_type
        self.service_name = name
        self._reader, self._writer, self._response_cls = _endpoints(
            context, srv_type, name, server=True)
        self._request_cls = service_wire_class(f'{srv_type}_Request')
        self._raw = RawReader(self._reader)
        self._handler = handler
        self.condition = ReadCondition(self._reader, _NEW)
        self.guid = self._reader.get_guid().bytes
        self.writer_guid = self._writer.get_guid().bytes

    def take(self, limit: int = 16) -> list[Any]:
        """Requests waiting to be answered."""
        taken = self._raw.take(_ANY, limit)
        if isinstance(taken, int):
            return []
        return [self._request_cls.deserialize(d) for d, info in taken if info.valid_data]

    def callback(self, request: Any) -> None:
        """Answer one request (called by the executor)."""
        response = self._response_cls(client_guid=request.client_guid,
                                      sequence_number=request.sequence_number)
        response = self._handler(request, response)
        self._writer.write(response)

    def destroy(self) -> None:
        """Stop answering."""
        self._reader = self._writer = self._raw = None  # type: ignore[assignment]


class Client:
    """Calls a service synchronously (for command-line tools)."""

    _sequence = itertools.count(1)

    def __init__(self, context: Any, srv_type: str, name: str) -> None:
        self.srv_type = srv_type
        self._reader, self._writer, self._request_cls = _endpoints(
            context, srv_type, name, server=False)
        self._guid = random.getrandbits(63)
        self._context = context
        self._waitset = WaitSet(context.participant)
        self._waitset.attach(ReadCondition(self._reader, _NEW))
        self._waker = context.new_waker()  # shutdown and signals end a call's wait
        self._waitset.attach(self._waker)
        self._response_cls = service_wire_class(f'{srv_type}_Response')
        self._raw = RawReader(self._reader)
        self._lock = threading.Lock()

    def service_is_ready(self) -> bool:
        """True once a server's request reader and reply writer are matched."""
        return bool(self._writer.get_matched_subscriptions()
                    and self._reader.get_matched_publications())

    def wait_for_service(self, timeout_sec: float | None) -> bool:
        """Sleep until a server is matched (True), or the timeout or shutdown (False)."""
        return bool(self._context.wait_for(self.service_is_ready, timeout_sec,
                                           entities=(self._writer, self._reader)))

    def call(self, timeout_sec: float = 5.0, **fields: Any) -> Any:
        """Send a request with ``fields``; the response, or TimeoutError."""
        with self._lock:
            seq = next(self._sequence)
            request = self._request_cls(client_guid=self._guid, sequence_number=seq, **fields)
            self._writer.write(request)
            end = time.monotonic() + timeout_sec
            while (left := end - time.monotonic()) > 0 and self._context.ok():
                self._waitset.wait(int(left * 1e9))
                taken = self._raw.take(_ANY, 16)
                for data, info in [] if isinstance(taken, int) else taken:
                    if not info.valid_data:
                        continue
                    reply = self._response_cls.deserialize(data)
                    if reply.client_guid == self._guid and reply.sequence_number == seq:
                        return reply
        if not self._context.ok():
            raise RuntimeError(f'{self.srv_type} call ended: the context was shut down')
        raise TimeoutError(f'no reply from {self.srv_type} within {timeout_sec} s')
