"""
Actions with rclpy's API (``rclpy.action`` of Jazzy) on the built-in runtime.

An action ``<name>`` is what rcl_action makes of it: the services ``<name>/_action/send_goal``
(``pkg/action/Name_SendGoal``), ``<name>/_action/cancel_goal`` (``action_msgs/srv/CancelGoal``)
and ``<name>/_action/get_result`` (``pkg/action/Name_GetResult``), all with the services' default
QoS, and the topics ``<name>/_action/feedback`` (``Name_FeedbackMessage``, reliable, volatile,
depth 10) and ``<name>/_action/status`` (``action_msgs/msg/GoalStatusArray``, reliable,
transient local, depth 1). The services use rmw_cyclonedds' layout (:mod:`worm_dds.service`).

The goal state machine is rcl_action's (ACCEPTED → EXECUTING → CANCELING → SUCCEEDED, ABORTED,
CANCELED), and cancel requests are matched as ``rcl_action_process_cancel_request`` matches them
(a zero goal id cancels every goal, a stamp every goal accepted at or before it). As in rclpy, a
cancel request is refused unless ``cancel_callback`` accepts it. Callbacks are plain functions;
an ``execute_callback`` may also be a coroutine function that awaits this module's
:class:`Future` (it is resumed when the future completes, not polled).
"""

from __future__ import annotations

from collections.abc import Callable, Generator
import dataclasses
from enum import Enum
import inspect
import itertools
import random
import threading
import time
from typing import Any
import uuid

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState

from worm_dds.entities import Subscription
from worm_dds.errors import WormError
from worm_dds.private import RawReader
from worm_dds.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from worm_dds.service import _endpoints
from worm_dds.typesupport import message_class, ros_type_name, service_wire_class


__all__ = ['ActionClient', 'ActionServer', 'CancelResponse', 'ClientGoalHandle', 'Future',
           'GoalResponse', 'GoalTransitionError', 'ServerGoalHandle']

_ANY = SampleState.Any | ViewState.Any | InstanceState.Any
_NEW = SampleState.NotRead | ViewState.Any | InstanceState.Any

#: action_msgs/msg/GoalStatus values.
UNKNOWN, ACCEPTED, EXECUTING, CANCELING, SUCCEEDED, CANCELED, ABORTED = range(7)
#: action_msgs/srv/CancelGoal return codes.
ERROR_NONE, ERROR_REJECTED, ERROR_UNKNOWN_GOAL_ID, ERROR_GOAL_TERMINATED = range(4)

#: rcl_action's goal state machine: (state, event) -> new state.
_TRANSITIONS = {
    (ACCEPTED, 'execute'): EXECUTING, (ACCEPTED, 'cancel_goal'): CANCELING,
    (EXECUTING, 'cancel_goal'): CANCELING, (EXECUTING, 'succeed'): SUCCEEDED,
    (EXECUTING, 'abort'): ABORTED, (CANCELING, 'succeed'): SUCCEEDED,
    (CANCELING, 'abort'): ABORTED, (CANCELING, 'canceled'): CANCELED,
}
_STATUS_NAMES = ('UNKNOWN', 'ACCEPTED', 'EXECUTING', 'CANCELING', 'SUCCEEDED', 'CANCELED',
                 'ABORTED')

#: qos_profile_action_status_default of rclpy.
STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
FEEDBACK_QOS = QoSProfile(depth=10)


class GoalResponse(Enum):
    """Possible goal responses (rclpy.action.GoalResponse)."""

    REJECT = 1
    ACCEPT = 2


class CancelResponse(Enum):
    """Possible cancel responses (rclpy.action.CancelResponse)."""

    REJECT = 1
    ACCEPT = 2


class GoalTransitionError(WormError, RuntimeError):
    """A goal event its state does not allow (rcl_action's state machine), e.g. succeed twice."""


class Future:
    """The outcome of an asynchronous call, as rclpy.task.Future (single-threaded use)."""

    def __init__(self) -> None:
        self._done = False
        self._cancelled = False
        self._result: Any = None
        self._exception: BaseException | None = None
        self._callbacks: list[Callable[[Future], None]] = []

    def done(self) -> bool:
        """True once a result or an exception is set, or the future is cancelled."""
        return self._done

    def cancelled(self) -> bool:
        """True if cancelled."""
        return self._cancelled

    def cancel(self) -> None:
        """Cancel a pending future."""
        if not self._done:
            self._cancelled = True
            self._finish()

    def result(self) -> Any:
        """The result (None while pending); raises the exception that was set."""
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self) -> BaseException | None:
        """The exception that was set, if any."""
        return self._exception

    def set_result(self, result: Any) -> None:
        """Complete with ``result``; the done callbacks run now."""
        self._result = result
        self._finish()

    def set_exception(self, exception: BaseException) -> None:
        """Complete with ``exception``."""
        self._exception = exception
        self._finish()

    def add_done_callback(self, callback: Callable[[Future], None]) -> None:
        """Call ``callback(self)`` when done (now, if done already)."""
        if self._done:
            callback(self)
        else:
            self._callbacks.append(callback)

    def _finish(self) -> None:
        self._done = True
        callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback(self)

    def __await__(self) -> Generator[Future, None, Any]:
        while not self._done:
            yield self
        return self.result()


def _run_coroutine(coroutine: Any, future: Future) -> None:
    """Drive ``coroutine`` to ``future``: resumed whenever the future it waits for completes."""
    def step(_done: Future | None = None) -> None:
        try:
            awaited = coroutine.send(None)
        except StopIteration as stop:
            future.set_result(stop.value)
            return
        except Exception as err:  # the caller's code: its failure goes to the future
            future.set_exception(err)
            return
        if not isinstance(awaited, Future):
            future.set_exception(TypeError(
                f'an execute coroutine on this runtime awaits worm_dds futures, not {awaited!r}'))
            coroutine.close()
            return
        awaited.add_done_callback(step)
    step()


def _uuid_bytes(goal_id: Any) -> bytes:
    return bytes(bytearray(goal_id.uuid))


def _fields(msg: Any) -> dict[str, Any]:
    return {f.name: getattr(msg, f.name) for f in dataclasses.fields(msg)}


class _Endpoint:
    """A service reader (server side) or reply reader (client side) the executor serves."""

    def __init__(self, context: Any, srv_type: str, name: str, *, server: bool,
                 on_sample: Callable[[Any], None]) -> None:
        self.srv_type, self.service_name = srv_type, name
        self._reader, self._writer, self._write_cls = _endpoints(context, srv_type, name,
                                                                 server=server)
        self._read_cls = service_wire_class(f'{srv_type}_{"Request" if server else "Response"}')
        self._raw = RawReader(self._reader)
        self.condition = ReadCondition(self._reader, _NEW)
        self.guid = self._reader.get_guid().bytes
        self.writer_guid = self._writer.get_guid().bytes
        self.callback = on_sample

    def take(self, limit: int = 16) -> list[Any]:
        """Samples waiting (wire classes: header fields first)."""
        if self._raw is None:
            return []
        taken = self._raw.take(_ANY, limit)
        if isinstance(taken, int):
            return []
        return [self._read_cls.deserialize(d) for d, info in taken if info.valid_data]

    def write(self, client_guid: int, sequence_number: int, msg: Any) -> None:
        """Write ``msg`` (a request or response message) with rmw_cyclonedds' header."""
        if self._writer is not None:
            self._writer.write(self._write_cls(client_guid=client_guid,
                                               sequence_number=sequence_number, **_fields(msg)))

    def matched(self) -> bool:
        """True once the peer's reader and writer are both matched."""
        return bool(self._writer.get_matched_subscriptions()
                    and self._reader.get_matched_publications())

    @property
    def entities(self) -> tuple[Any, Any]:
        """The reader and the writer (for waits on matching)."""
        return self._reader, self._writer

    def destroy(self) -> None:
        """Stop reading and writing."""
        self._reader = self._writer = self._raw = None  # type: ignore[assignment]


class _Attachment:
    """The endpoints of one action server or client, registered with its node."""

    def __init__(self, node: Any, action_type: Any, action_name: str) -> None:
        self._node = node
        self.action_type = action_type
        self.type_name = ros_type_name(action_type)
        self.name = node.resolve_topic_name(action_name)
        self._items: list[_Endpoint] = []
        self._entities: list[Any] = []

    def service(self, suffix: str, srv_type: str, server: bool,
                on_sample: Callable[[Any], None]) -> _Endpoint:
        item = _Endpoint(self._node.context, srv_type, f'{self.name}/_action/{suffix}',
                         server=server, on_sample=on_sample)
        self._items.append(item)
        node = self._node
        node._services.append(item)
        node._entry.readers.append(item.guid)
        node._entry.writers.append(item.writer_guid)
        node._graph_changed()
        return item

    def publisher(self, suffix: str, msg_type: Any, qos: QoSProfile) -> Any:
        pub = self._node.create_publisher(msg_type, f'{self.name}/_action/{suffix}', qos)
        self._entities.append(pub)
        return pub

    def subscription(self, suffix: str, msg_type: Any, callback: Callable[[Any], None],
                     qos: QoSProfile) -> Any:
        sub = self._node.create_subscription(msg_type, f'{self.name}/_action/{suffix}',
                                             callback, qos)
        self._entities.append(sub)
        return sub

    def destroy(self) -> None:
        node = self._node
        for item in self._items:
            if item in node._services:
                node._services.remove(item)
            for guids, guid in ((node._entry.readers, item.guid),
                                (node._entry.writers, item.writer_guid)):
                if guid in guids:
                    guids.remove(guid)
            item.destroy()
        self._items = []
        for entity in self._entities:
            if isinstance(entity, Subscription):
                node.destroy_subscription(entity)
            else:
                node.destroy_publisher(entity)
        self._entities = []
        node._graph_changed()


def default_handle_accepted_callback(goal_handle: ServerGoalHandle) -> None:
    """Execute the goal."""
    goal_handle.execute()


def default_goal_callback(goal_request: Any) -> GoalResponse:
    """Accept all goals."""
    return GoalResponse.ACCEPT


def default_cancel_callback(cancel_request: Any) -> CancelResponse:
    """No cancellations."""
    return CancelResponse.REJECT


class ServerGoalHandle:
    """One accepted goal of an :class:`ActionServer` (rclpy.action.server.ServerGoalHandle)."""

    def __init__(self, server: ActionServer, goal_info: Any, goal_request: Any) -> None:
        self._server = server
        self._goal_info = goal_info
        self._request = goal_request
        self._status = ACCEPTED
        self._cancel_requested = False
        self.terminal_ns: int | None = None

    @property
    def request(self) -> Any:
        """The goal (``Action.Goal``)."""
        return self._request

    @property
    def goal_id(self) -> Any:
        """The goal's unique_identifier_msgs/UUID."""
        return self._goal_info.goal_id

    @property
    def goal_info(self) -> Any:
        """action_msgs/GoalInfo: the goal id and the acceptance stamp."""
        return self._goal_info

    @property
    def is_active(self) -> bool:
        """True while ACCEPTED, EXECUTING or CANCELING."""
        return self._status in (ACCEPTED, EXECUTING, CANCELING)

    @property
    def is_cancel_requested(self) -> bool:
        """True once a cancel request was accepted (CANCELING)."""
        return self._status == CANCELING

    @property
    def status(self) -> int:
        """action_msgs/GoalStatus value."""
        return self._status

    def _update_state(self, event: str) -> None:
        new = _TRANSITIONS.get((self._status, event))
        if new is None:
            raise GoalTransitionError(
                f'goal event {event} is not allowed in state {_STATUS_NAMES[self._status]}')
        self._status = new
        if not self.is_active:
            self.terminal_ns = time.monotonic_ns()
        self._server._publish_status()

    def execute(self, execute_callback: Callable[[ServerGoalHandle], Any] | None = None) -> None:
        """Start executing (EXECUTING unless a cancel came first) and run the execute callback."""
        if not self.is_cancel_requested:
            self._update_state('execute')
        self._server._execute(self, execute_callback)

    def publish_feedback(self, feedback: Any) -> None:
        """Publish ``feedback`` (``Action.Feedback``) for this goal."""
        if not isinstance(feedback, self._server.action_type.Feedback):
            raise TypeError(f'feedback must be {self._server.action_type.Feedback.__name__}')
        self._server._feedback_pub.publish(self._server.action_type.Impl.FeedbackMessage(
            goal_id=self.goal_id, feedback=feedback))

    def succeed(self) -> None:
        """The goal succeeded."""
        self._update_state('succeed')

    def abort(self) -> None:
        """The goal was aborted."""
        self._update_state('abort')

    def canceled(self) -> None:
        """The goal was canceled."""
        self._update_state('canceled')

    def destroy(self) -> None:
        """Nothing to release (rclpy's frees its rcl handle)."""


class ActionServer:
    """Serves an action (rclpy.action.ActionServer's constructor and behaviour)."""

    def __init__(self, node: Any, action_type: Any, action_name: str,
                 execute_callback: Callable[[ServerGoalHandle], Any], *,
                 callback_group: Any = None,
                 goal_callback: Callable[[Any], GoalResponse] = default_goal_callback,
                 handle_accepted_callback: Callable[[ServerGoalHandle], None] =
                 default_handle_accepted_callback,
                 cancel_callback: Callable[[ServerGoalHandle], CancelResponse] =
                 default_cancel_callback,
                 goal_service_qos_profile: Any = None, result_service_qos_profile: Any = None,
                 cancel_service_qos_profile: Any = None,
                 feedback_pub_qos_profile: QoSProfile = FEEDBACK_QOS,
                 status_pub_qos_profile: QoSProfile = STATUS_QOS,
                 result_timeout: int = 900) -> None:
        self._node = node
        self._action_type = action_type
        self._logger = node.get_logger()
        self._execute_callback = execute_callback
        self.register_goal_callback(goal_callback)
        self.register_cancel_callback(cancel_callback)
        self.register_handle_accepted_callback(handle_accepted_callback)
        self._result_timeout_ns = int(result_timeout * 1e9)
        self._goals: dict[bytes, ServerGoalHandle] = {}
        self._results: dict[bytes, Any] = {}
        self._waiting: dict[bytes, list[tuple[int, int]]] = {}
        self._lock = threading.RLock()
        self._attachment = _Attachment(node, action_type, action_name)
        name = self._attachment.type_name
        self._send_goal = self._attachment.service('send_goal', f'{name}_SendGoal', True,
                                                   self._on_goal)
        self._cancel = self._attachment.service('cancel_goal', 'action_msgs/srv/CancelGoal',
                                                True, self._on_cancel)
        self._get_result = self._attachment.service('get_result', f'{name}_GetResult', True,
                                                    self._on_get_result)
        self._feedback_pub = self._attachment.publisher(
            'feedback', action_type.Impl.FeedbackMessage, feedback_pub_qos_profile)
        self._status_pub = self._attachment.publisher(
            'status', action_type.Impl.GoalStatusMessage, status_pub_qos_profile)
        self._publish_status()

    @property
    def action_type(self) -> Any:
        """The action type (``pkg/action/Name`` class)."""
        return self._action_type

    def register_goal_callback(self, goal_callback: Callable[[Any], GoalResponse] | None) -> None:
        """Decide on new goals (``goal_callback(goal) -> GoalResponse``); None: accept all."""
        self._goal_callback = goal_callback or default_goal_callback

    def register_cancel_callback(
            self, cancel_callback: Callable[[ServerGoalHandle], CancelResponse] | None) -> None:
        """Decide on cancel requests; None: refuse them (rclpy's default)."""
        self._cancel_callback = cancel_callback or default_cancel_callback

    def register_handle_accepted_callback(
            self, callback: Callable[[ServerGoalHandle], None] | None) -> None:
        """Called with each accepted goal's handle; None: execute it at once."""
        self._handle_accepted_callback = callback or default_handle_accepted_callback

    def register_execute_callback(self,
                                  execute_callback: Callable[[ServerGoalHandle], Any]) -> None:
        """The callback that executes goals and returns their result."""
        if not callable(execute_callback):
            raise TypeError('Failed to register goal execution callback: not callable')
        self._execute_callback = execute_callback

    # --- services -------------------------------------------------------------------------

    def _on_goal(self, request: Any) -> None:
        key = _uuid_bytes(request.goal_id)
        goal_info = message_class('action_msgs/msg/GoalInfo')(goal_id=request.goal_id)
        accepted = False
        if key not in self._goals:
            response = self._goal_callback(request.goal)
            if not isinstance(response, GoalResponse):
                self._logger.warning(
                    'Goal request callback did not return a GoalResponse type. Rejecting goal.')
            else:
                accepted = response == GoalResponse.ACCEPT
        if accepted:
            goal_info.stamp = self._node.get_clock().now().to_msg()
            handle = ServerGoalHandle(self, goal_info, request.goal)
            self._goals[key] = handle
        reply = self._action_type.Impl.SendGoalService.Response(accepted=accepted,
                                                                stamp=goal_info.stamp)
        self._send_goal.write(request.client_guid, request.sequence_number, reply)
        if accepted:
            self._publish_status()
            self._handle_accepted_callback(handle)

    def _on_cancel(self, request: Any) -> None:
        info = request.goal_info
        key = _uuid_bytes(info.goal_id)
        stamp_ns = int(info.stamp.sec) * 1_000_000_000 + int(info.stamp.nanosec)
        every, before = key == bytes(16), stamp_ns > 0
        candidates = [h for k, h in self._goals.items()
                      if (every and not before) or k == key
                      or (before and _stamp_ns(h.goal_info) <= stamp_ns)]
        response = self._action_type.Impl.CancelGoalService.Response()
        code = ERROR_NONE
        if not every and key not in self._goals and not before:
            code = ERROR_UNKNOWN_GOAL_ID
        cancelable = [h for h in candidates if h.status in (ACCEPTED, EXECUTING)]
        if candidates and not cancelable and not before and not every:
            code = ERROR_GOAL_TERMINATED
        canceling = []
        for handle in cancelable:
            if self._cancel_callback(handle) == CancelResponse.ACCEPT:
                try:
                    handle._update_state('cancel_goal')
                except GoalTransitionError as err:
                    self._logger.debug(f'Failed to cancel goal in cancel callback: {err}')
                    continue
                canceling.append(handle.goal_info)
        if cancelable and not canceling:
            code = ERROR_REJECTED
        response.return_code = code
        response.goals_canceling = canceling
        self._cancel.write(request.client_guid, request.sequence_number, response)

    def _on_get_result(self, request: Any) -> None:
        key = _uuid_bytes(request.goal_id)
        if key not in self._goals:
            reply = self._action_type.Impl.GetResultService.Response(status=UNKNOWN)
            self._get_result.write(request.client_guid, request.sequence_number, reply)
        elif key in self._results:
            self._get_result.write(request.client_guid, request.sequence_number,
                                   self._results[key])
        else:
            self._waiting.setdefault(key, []).append((request.client_guid,
                                                      request.sequence_number))

    # --- execution ------------------------------------------------------------------------

    def _execute(self, handle: ServerGoalHandle,
                 callback: Callable[[ServerGoalHandle], Any] | None) -> None:
        callback = callback or self._execute_callback
        done = Future()
        done.add_done_callback(lambda future: self._finish(handle, future))
        if inspect.iscoroutinefunction(callback):
            _run_coroutine(callback(handle), done)
            return
        try:
            done.set_result(callback(handle))
        except Exception as err:  # the user's callback: an empty result, as rclpy sends
            done.set_exception(err)

    def _finish(self, handle: ServerGoalHandle, future: Future) -> None:
        error = future.exception()
        if error is not None:
            self._logger.error(f'Error raised in execute callback: {error}')
            result = self._action_type.Result()
        else:
            result = future.result()
        if handle.is_active:
            self._logger.warning('Goal state not set, assuming aborted. Goal ID: '
                                 f'{uuid.UUID(bytes=_uuid_bytes(handle.goal_id))}')
            handle.abort()
        key = _uuid_bytes(handle.goal_id)
        reply = self._action_type.Impl.GetResultService.Response(status=handle.status,
                                                                 result=result)
        self._results[key] = reply
        for client_guid, sequence_number in self._waiting.pop(key, []):
            self._get_result.write(client_guid, sequence_number, reply)

    def _publish_status(self) -> None:
        now = time.monotonic_ns()
        for key, handle in list(self._goals.items()):   # results kept result_timeout
            if handle.terminal_ns is not None and now - handle.terminal_ns > \
                    self._result_timeout_ns:
                del self._goals[key]
                self._results.pop(key, None)
        status_cls = message_class('action_msgs/msg/GoalStatus')
        self._status_pub.publish(self._action_type.Impl.GoalStatusMessage(status_list=[
            status_cls(goal_info=h.goal_info, status=h.status) for h in self._goals.values()]))

    def destroy(self) -> None:
        """Stop serving the action."""
        self._attachment.destroy()


def _stamp_ns(goal_info: Any) -> int:
    return int(goal_info.stamp.sec) * 1_000_000_000 + int(goal_info.stamp.nanosec)


class ClientGoalHandle:
    """A goal sent by an :class:`ActionClient` (rclpy.action.client.ClientGoalHandle)."""

    def __init__(self, client: ActionClient, goal_id: Any, response: Any) -> None:
        self._client = client
        self._goal_id = goal_id
        self._accepted = bool(response.accepted)
        self._stamp = response.stamp
        self._status = ACCEPTED if self._accepted else UNKNOWN

    @property
    def goal_id(self) -> Any:
        """The goal's unique_identifier_msgs/UUID."""
        return self._goal_id

    @property
    def stamp(self) -> Any:
        """When the server accepted the goal."""
        return self._stamp

    @property
    def accepted(self) -> bool:
        """True if the server accepted the goal."""
        return self._accepted

    @property
    def status(self) -> int:
        """The last action_msgs/GoalStatus value the server reported for the goal."""
        return self._status

    def get_result_async(self) -> Future:
        """A future of the GetResult response (``status`` and ``result``)."""
        if not self._accepted:
            raise RuntimeError('Cannot get result for a goal that was not accepted')
        return self._client._get_result_async(self)

    def cancel_goal_async(self) -> Future:
        """A future of the CancelGoal response."""
        return self._client._cancel_goal_async(self)


class ActionClient:
    """Sends goals to an action server (rclpy.action.ActionClient's API)."""

    _sequence = itertools.count(1)

    def __init__(self, node: Any, action_type: Any, action_name: str, *,
                 callback_group: Any = None, goal_service_qos_profile: Any = None,
                 result_service_qos_profile: Any = None, cancel_service_qos_profile: Any = None,
                 feedback_sub_qos_profile: QoSProfile = FEEDBACK_QOS,
                 status_sub_qos_profile: QoSProfile = STATUS_QOS) -> None:
        self._node = node
        self._action_type = action_type
        self._guid = random.getrandbits(63)
        self._pending: dict[tuple[str, int], Future] = {}
        self._feedback: dict[bytes, Callable[[Any], None]] = {}
        self._handles: dict[bytes, ClientGoalHandle] = {}
        self._attachment = _Attachment(node, action_type, action_name)
        name = self._attachment.type_name
        self._services = {
            'send_goal': self._attachment.service(
                'send_goal', f'{name}_SendGoal', False, self._reply('send_goal')),
            'cancel_goal': self._attachment.service(
                'cancel_goal', 'action_msgs/srv/CancelGoal', False, self._reply('cancel_goal')),
            'get_result': self._attachment.service(
                'get_result', f'{name}_GetResult', False, self._reply('get_result')),
        }
        self._attachment.subscription('feedback', action_type.Impl.FeedbackMessage,
                                      self._on_feedback, feedback_sub_qos_profile)
        self._attachment.subscription('status', action_type.Impl.GoalStatusMessage,
                                      self._on_status, status_sub_qos_profile)

    def _reply(self, service: str) -> Callable[[Any], None]:
        def on_reply(reply: Any) -> None:
            if reply.client_guid != self._guid:
                return
            future = self._pending.pop((service, reply.sequence_number), None)
            if future is not None:
                fields = {k: v for k, v in _fields(reply).items()
                          if k not in ('client_guid', 'sequence_number')}
                future.set_result(fields)
        return on_reply

    def _call(self, service: str, request: Any) -> Future:
        seq = next(self._sequence)
        future = Future()
        self._pending[(service, seq)] = future
        self._services[service].write(self._guid, seq, request)
        return future

    def server_is_ready(self) -> bool:
        """True once the server's three services are matched."""
        return all(item.matched() for item in self._services.values())

    def wait_for_server(self, timeout_sec: float | None = None) -> bool:
        """Sleep until the server is ready (True), or the timeout or shutdown (False)."""
        entities = [e for item in self._services.values() for e in item.entities]
        return bool(self._node.context.wait_for(self.server_is_ready, timeout_sec,
                                                entities=entities))

    def send_goal_async(self, goal: Any, feedback_callback: Callable[[Any], None] | None = None,
                        goal_uuid: Any = None) -> Future:
        """Send ``goal``; a future of its :class:`ClientGoalHandle`."""
        uuid_cls = message_class('unique_identifier_msgs/msg/UUID')
        goal_id = goal_uuid if goal_uuid is not None else uuid_cls(uuid=uuid.uuid4().bytes)
        key = _uuid_bytes(goal_id)
        request = self._action_type.Impl.SendGoalService.Request(goal_id=goal_id, goal=goal)
        if feedback_callback is not None:
            self._feedback[key] = feedback_callback
        handle_future = Future()

        def accepted(reply: Future) -> None:
            response = self._action_type.Impl.SendGoalService.Response(**reply.result())
            handle = ClientGoalHandle(self, goal_id, response)
            if handle.accepted:
                self._handles[key] = handle
            else:
                self._feedback.pop(key, None)
            handle_future.set_result(handle)
        self._call('send_goal', request).add_done_callback(accepted)
        return handle_future

    def _get_result_async(self, handle: ClientGoalHandle) -> Future:
        request = self._action_type.Impl.GetResultService.Request(goal_id=handle.goal_id)
        result_future = Future()

        def got(reply: Future) -> None:
            response = self._action_type.Impl.GetResultService.Response(**reply.result())
            key = _uuid_bytes(handle.goal_id)
            handle._status = response.status
            self._feedback.pop(key, None)
            self._handles.pop(key, None)
            result_future.set_result(response)
        self._call('get_result', request).add_done_callback(got)
        return result_future

    def _cancel_goal_async(self, handle: ClientGoalHandle) -> Future:
        info = message_class('action_msgs/msg/GoalInfo')(goal_id=handle.goal_id)
        request = self._action_type.Impl.CancelGoalService.Request(goal_info=info)
        cancel_future = Future()
        response_cls = self._action_type.Impl.CancelGoalService.Response
        self._call('cancel_goal', request).add_done_callback(
            lambda reply: cancel_future.set_result(response_cls(**reply.result())))
        return cancel_future

    def _on_feedback(self, msg: Any) -> None:
        callback = self._feedback.get(_uuid_bytes(msg.goal_id))
        if callback is not None:
            callback(msg)

    def _on_status(self, msg: Any) -> None:
        for status in msg.status_list:
            handle = self._handles.get(_uuid_bytes(status.goal_info.goal_id))
            if handle is not None:
                handle._status = int(status.status)

    def destroy(self) -> None:
        """Stop the client's endpoints."""
        self._attachment.destroy()
