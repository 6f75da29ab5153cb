"""``Node`` with the rclpy (Jazzy) API subset our nodes use, over Cyclone DDS."""

from __future__ import annotations

from collections.abc import Callable, Iterator
import dataclasses
from typing import Any

from worm_dds.context import Context, get_default_context
from worm_dds.endpoint_info import TopicEndpointInfo
from worm_dds.entities import period_from_seconds, Publisher, Subscription, Timer
from worm_dds.graph import NodeEntry
from worm_dds.logging import get_logger, RcutilsLogger
from worm_dds.names import (
    dds_topic_name,
    fully_qualified_node_name,
    resolve_node_identity,
    resolve_topic_name,
)
from worm_dds.parameter_service import ParameterService
from worm_dds.paramfile import parameter_overrides
from worm_dds.params import ParameterStore
from worm_dds.qos import as_profile, QoSProfile
from worm_dds.rosargs import parse_ros_args, RosArgs
from worm_dds.service import Service
from worm_dds.time import Clock, ROSClock
from worm_dds.time_source import TimeSource
from worm_dds.typesupport import message_class, ros_type_name


__all__ = ['Node']


class NotInitializedException(Exception):
    """Raised when a node is created before init()."""

    def __init__(self, what: str = 'cannot create node') -> None:
        super().__init__(f'rclpy.init() has not been called: {what}')


def _merge_args(context: Context, cli_args: list[str] | None,
                use_global: bool) -> tuple[RosArgs | None, RosArgs]:
    local = parse_ros_args(list(cli_args))[0] if cli_args else parse_ros_args([])[0]
    return (context.ros_args if use_global else None), local


class Node(ParameterStore):
    """A ROS 2 node: publishers, subscriptions, timers, parameters, logger and clock."""

    def __init__(self, node_name: str, *, context: Context | None = None,
                 cli_args: list[str] | None = None, namespace: str | None = None,
                 use_global_arguments: bool = True, enable_rosout: bool = True,
                 start_parameter_services: bool = True,
                 parameter_overrides: list[Any] | None = None,
                 allow_undeclared_parameters: bool = False,
                 automatically_declare_parameters_from_overrides: bool = False,
                 enable_logger_service: bool = False) -> None:
        self._context = get_default_context() if context is None else context
        if not self._context.ok():
            raise NotInitializedException()
        global_args, local_args = _merge_args(self._context, cli_args, use_global_arguments)
        self._args = [a for a in (global_args, local_args) if a is not None]
        name, namespace = resolve_node_identity(node_name, namespace or '', self._remaps())
        self._name = name
        self._namespace = namespace
        self._fqn = fully_qualified_node_name(namespace, name)
        logger_name = self._fqn.lstrip('/').replace('/', '.')
        self._logger = get_logger(logger_name)
        self._publishers: list[Publisher] = []
        self._subscriptions: list[Subscription] = []
        self._timers: list[Timer] = []
        self._executor: Any = None
        self._clock = ROSClock()
        self._entry = NodeEntry(namespace, name)
        self._context.participant  # noqa: B018 (create the participant and the graph now)
        overrides = {}
        for args in self._args:
            overrides.update(_overrides_for(args, self._fqn))
        for p in parameter_overrides or []:
            overrides[p.name] = p.value
        ParameterStore.__init__(self, overrides, allow_undeclared_parameters)
        self._parameter_event_pub = self.create_publisher(
            message_class('rcl_interfaces/msg/ParameterEvent'), '/parameter_events', 1000)
        if automatically_declare_parameters_from_overrides:
            for key, value in overrides.items():
                if not self.has_parameter(key):
                    self.declare_parameter(key, value)
        self._time_source = TimeSource(self)
        self._services: list[Any] = []
        if start_parameter_services:
            self._services = ParameterService(self).services
            for service in self._services:
                self._entry.readers.append(service.guid)
                self._entry.writers.append(service.writer_guid)
        self._context.graph.add_node(self._entry)

    # Names ---------------------------------------------------------------------------------
    def _remaps(self) -> list[Any]:
        rules: list[Any] = []
        for args in reversed(self._args):  # local rules before global ones, as rcl does
            rules.extend(args.remaps)
        return rules

    def get_name(self) -> str:
        """The node's name."""
        return self._name

    def get_namespace(self) -> str:
        """The node's namespace."""
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        """``namespace/name``."""
        return self._fqn

    def resolve_topic_name(self, topic: str, *, only_expand: bool = False) -> str:
        """Expand ``topic`` against this node's name and namespace, then remap it."""
        return resolve_topic_name(topic, self._name, self._namespace,
                                  () if only_expand else self._remaps())

    def get_logger(self) -> RcutilsLogger:
        """The node's logger."""
        return self._logger

    def get_clock(self) -> ROSClock:
        """The node's ROS clock (follows /clock when use_sim_time is true)."""
        return self._clock

    @property
    def context(self) -> Context:
        """The node's context."""
        return self._context

    @property
    def executor(self) -> Any:
        """The executor this node was added to, if any."""
        return self._executor

    @executor.setter
    def executor(self, executor: Any) -> None:
        self._executor = executor

    @property
    def publishers(self) -> Iterator[Publisher]:
        """The node's publishers."""
        yield from self._publishers

    @property
    def subscriptions(self) -> Iterator[Subscription]:
        """The node's subscriptions."""
        yield from self._subscriptions

    @property
    def services(self) -> Iterator[Any]:
        """The node's services (its parameter services and those it created)."""
        yield from self._services

    @property
    def timers(self) -> Iterator[Timer]:
        """The node's timers."""
        yield from self._timers

    # Entities ------------------------------------------------------------------------------
    def create_publisher(self, msg_type: type, topic: str, qos_profile: QoSProfile | int, *,
                         callback_group: Any = None, event_callbacks: Any = None,
                         qos_overriding_options: Any = None,
                         publisher_class: Any = None) -> Publisher:
        """Create a publisher on ``topic`` (resolved and remapped)."""
        pub = Publisher(self._context, msg_type, self.resolve_topic_name(topic),
                        as_profile(qos_profile))
        self._publishers.append(pub)
        self._entry.writers.append(pub.guid)
        self._graph_changed()
        return pub

    def create_subscription(self, msg_type: type, topic: str, callback: Callable[[Any], None],
                            qos_profile: QoSProfile | int, *, callback_group: Any = None,
                            event_callbacks: Any = None, qos_overriding_options: Any = None,
                            raw: bool = False) -> Subscription:
        """Create a subscription; ``callback`` runs in the executor for each message."""
        sub = Subscription(self._context, msg_type, self.resolve_topic_name(topic), callback,
                           as_profile(qos_profile), raw)
        self._subscriptions.append(sub)
        self._entry.readers.append(sub.guid)
        self._graph_changed()
        return sub

    def create_timer(self, timer_period_sec: float, callback: Callable[[], Any],
                     callback_group: Any = None, clock: Clock | None = None,
                     autostart: bool = True) -> Timer:
        """Call ``callback`` every ``timer_period_sec`` of the node's clock."""
        timer = Timer(callback, period_from_seconds(timer_period_sec),
                      self._clock if clock is None else clock, autostart)
        self._timers.append(timer)
        self._wake()
        return timer

    def create_service(self, srv_type: Any, srv_name: str,
                       callback: Callable[[Any, Any], Any], *, qos_profile: Any = None,
                       callback_group: Any = None) -> Service:
        """Answer ``srv_type`` requests on ``srv_name`` (resolved as a topic) in the executor.

        ``callback(request, response)`` returns the response, as in rclpy (a new Response too).
        """
        def handler(request: Any, response: Any) -> Any:
            result = callback(request, response)
            if result is not response:
                for f in dataclasses.fields(srv_type.Response):
                    setattr(response, f.name, getattr(result, f.name))
            return response
        service = Service(self._context, ros_type_name(srv_type),
                          self.resolve_topic_name(srv_name), handler)
        self._services.append(service)
        self._entry.readers.append(service.guid)
        self._entry.writers.append(service.writer_guid)
        self._graph_changed()
        return service

    def destroy_service(self, service: Service) -> bool:
        """Stop answering a service of this node."""
        if service not in self._services:
            return False
        self._services.remove(service)
        for guids, guid in ((self._entry.readers, service.guid),
                            (self._entry.writers, service.writer_guid)):
            if guid in guids:
                guids.remove(guid)
        service.destroy()
        self._graph_changed()
        return True

    def destroy_publisher(self, publisher: Publisher) -> bool:
        """Destroy a publisher of this node."""
        return self._destroy(publisher, self._publishers, self._entry.writers)

    def destroy_subscription(self, subscription: Subscription) -> bool:
        """Destroy a subscription of this node."""
        return self._destroy(subscription, self._subscriptions, self._entry.readers)

    def destroy_timer(self, timer: Timer) -> bool:
        """Destroy a timer of this node."""
        if timer not in self._timers:
            return False
        timer.destroy()
        self._timers.remove(timer)
        self._wake()
        return True

    def _destroy(self, entity: Any, owner: list[Any], guids: list[bytes]) -> bool:
        if entity not in owner:
            return False
        owner.remove(entity)
        if entity.guid in guids:
            guids.remove(entity.guid)
        entity.destroy()
        self._graph_changed()
        return True

    def _graph_changed(self) -> None:
        if self._context.graph.has_node(self._entry):
            self._context.graph.publish()
        self._wake()

    def _wake(self) -> None:
        if self._executor is not None:
            self._executor.wake()

    def destroy_node(self) -> None:
        """Destroy every entity of the node and leave the graph."""
        if self._executor is not None:
            self._executor.remove_node(self)
        for timer in list(self._timers):
            self.destroy_timer(timer)
        for sub in list(self._subscriptions):
            self._destroy(sub, self._subscriptions, self._entry.readers)
        for pub in list(self._publishers):
            self._destroy(pub, self._publishers, self._entry.writers)
        for service in self._services:
            service.destroy()
        self._services = []
        self._context.graph.remove_node(self._entry)

    # Graph ---------------------------------------------------------------------------------
    def get_topic_names_and_types(self, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        """Topics and their types known in the domain."""
        return self._context.graph.topic_names_and_types()

    def count_publishers(self, topic_name: str) -> int:
        """Publishers on ``topic_name`` (resolved) in the domain."""
        return self._context.graph.count('pub', self.resolve_topic_name(topic_name))

    def count_subscribers(self, topic_name: str) -> int:
        """Subscriptions on ``topic_name`` (resolved) in the domain."""
        return self._context.graph.count('sub', self.resolve_topic_name(topic_name))

    def get_publishers_info_by_topic(self, topic_name: str,
                                     no_mangle: bool = False) -> list[TopicEndpointInfo]:
        """Publishers on a topic: node, type, type hash, GID and offered QoS of each.

        ``topic_name`` is expanded and remapped, as rclpy does; with ``no_mangle`` it is a DDS
        topic name used as it is, and the types are DDS type names.
        """
        return self._info_by_topic('pub', topic_name, no_mangle)

    def get_subscriptions_info_by_topic(self, topic_name: str,
                                        no_mangle: bool = False) -> list[TopicEndpointInfo]:
        """Subscriptions on a topic: as get_publishers_info_by_topic, with requested QoS."""
        return self._info_by_topic('sub', topic_name, no_mangle)

    def _info_by_topic(self, kind: str, topic_name: str,
                       no_mangle: bool) -> list[TopicEndpointInfo]:
        name = topic_name if no_mangle else dds_topic_name(self.resolve_topic_name(topic_name))
        return self._context.graph.endpoints_info(kind, name, demangle=not no_mangle)

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """(name, namespace) of every node announced in the domain."""
        return self._context.graph.node_names_and_namespaces()

    def get_node_names(self) -> list[str]:
        """Names of every node announced in the domain."""
        return [name for name, _ns in self.get_node_names_and_namespaces()]

    def _publish_parameter_event(self, new: list[Any], changed: list[Any]) -> None:
        event_cls = message_class('rcl_interfaces/msg/ParameterEvent')
        event = event_cls(stamp=self._clock.now().to_msg(), node=self._fqn,
                          new_parameters=new, changed_parameters=changed)
        self._parameter_event_pub.publish(event)


def _overrides_for(args: RosArgs, node_fqn: str) -> dict[str, Any]:
    return parameter_overrides(args.param_sources, node_fqn)
