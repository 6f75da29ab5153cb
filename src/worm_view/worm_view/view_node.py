"""
The view node: the robot's topics on a Foxglove WebSocket server, guarded commands back.

Wiring only: parameters (:mod:`worm_view.view_params`) → config
(:class:`~worm_view.config.ViewConfig`) → the server (:class:`~worm_view.server.ViewServer`).
Each wanted topic is subscribed raw once it has a publisher (:func:`~worm_view.channels.
plan_topics`) and its CDR is logged on a channel unchanged; the two joint states also move the
scene's frame trees (:class:`~worm_view.scene.Scene`) on ``<namespace>/view/tf``. A client's
message that passes the gate is published as it is. See docs/view.md.
"""

from __future__ import annotations

import threading
import time
from typing import Any

from worm_common import messages, ros
from worm_common.node_main import spin_node
from worm_common.parameters import declare
from worm_common.refusals import RefusalLog
from worm_view import schemas
from worm_view.assets import robot_assets
from worm_view.channels import Offered, plan_topics, TopicPlan
from worm_view.config import ViewConfig
from worm_view.errors import ViewStartError
from worm_view.joint_cdr import JointStateCdrError, read_joint_state
from worm_view.scene import Scene
from worm_view.server import ClientCommand, CommandGate, log_frames, ServerSettings, ViewServer
from worm_view.topics import Allowlist, resolve
from worm_view.view_params import config_from, PARAMETERS


__all__ = ['ViewNode', 'main']



class ViewNode(ros.Node):
    """Serves the robot's topics to Foxglove; publishes the allowed commands of its clients."""

    def __init__(self) -> None:
        super().__init__('view')
        self._config: ViewConfig = declare(self, PARAMETERS, config_from, 'view parameters')
        c = self._config
        self._wanted = [resolve(t, c.namespace) for t in c.topics]
        self._trees = {resolve('joint_states', c.namespace): 'robot',
                       resolve('twin/joint_states', c.namespace): 'twin'}
        self._allow = Allowlist(c.allow_publish, c.namespace, self._graph_type)
        self._lock = threading.Lock()
        self._command_pubs: dict[str, Any] = {}
        self._view_channels: dict[str, Any] = {}
        self._served: set[str] = set()
        self._notes = RefusalLog(prefix='')
        self._bad_joints = RefusalLog(prefix='scene: ')
        settings = ServerSettings(c.host, c.port, c.backlog)
        try:
            self.server = ViewServer(settings, robot_assets(),
                                     CommandGate(self._allow, c.max_client_message),
                                     self._forward, self.get_logger())
        except ViewStartError as err:
            self.get_logger().fatal(str(err))
            raise
        self._scene = Scene(c.twin_offset)
        self._frames = self.server.frames_channel(resolve('view/tf', c.namespace))
        for topic in self._allow.topics:  # advertised at once: the Publish panel needs the type
            type_name = self._allow.type_of(topic)
            if type_name and schemas.known(type_name):
                self._channel(topic, type_name)
        self.create_timer(c.discovery_period, self._discover)
        self.get_logger().info(f'view up: {self.server.url} (open in Foxglove: '
                               f'{self.server.app_url()}); serving {len(self._wanted)} topics '
                               f'under {c.namespace} as they appear; clients may publish to '
                               f'{", ".join(self._allow.topics) or "nothing"}')

    def _graph_type(self, topic: str) -> str | None:
        types = dict(self.get_topic_names_and_types()).get(topic)
        return str(types[0]) if types else None

    def _offered(self, topic: str) -> list[Offered]:
        return [Offered(i.qos_profile.reliability == ros.ReliabilityPolicy.RELIABLE,
                        i.qos_profile.durability == ros.DurabilityPolicy.TRANSIENT_LOCAL)
                for i in self.get_publishers_info_by_topic(topic)]

    def _discover(self) -> None:
        if self._served.issuperset(self._wanted):
            return
        graph = {name: list(types) for name, types in self.get_topic_names_and_types()}
        plans, reasons = plan_topics(self._wanted, self._served, graph, self._offered,
                                     schemas.known)
        for reason in reasons:
            self._notes.warn(self.get_logger(), reason)
        for plan in plans:
            self._serve(plan)

    def _serve(self, plan: TopicPlan) -> None:
        channel = self._channel(plan.topic, plan.type_name)
        tree = self._trees.get(plan.topic)

        def deliver(data: bytes) -> None:
            data = bytes(data)
            channel.log(data, log_time=time.time_ns())
            if tree is not None and self._frames.has_sinks():
                self._move(tree, data)
        r, d = ros.ReliabilityPolicy, ros.DurabilityPolicy
        qos = ros.QoSProfile(depth=10, reliability=r.RELIABLE if plan.reliable else r.BEST_EFFORT,
                             durability=d.TRANSIENT_LOCAL if plan.transient_local else d.VOLATILE)
        self.create_subscription(messages.get(plan.type_name), plan.topic, deliver, qos,
                                 raw=True)
        self._served.add(plan.topic)
        self.get_logger().info(f'serving {plan.topic} ({plan.type_name})')

    def _channel(self, topic: str, type_name: str) -> Any:
        if topic not in self._view_channels:
            self._view_channels[topic] = self.server.channel(topic, type_name,
                                                        schemas.definition(type_name))
        return self._view_channels[topic]

    def _move(self, tree: str, data: bytes) -> None:
        try:
            sample = read_joint_state(data)
        except JointStateCdrError as err:
            self._bad_joints.warn(self.get_logger(), f'{tree} joint state unreadable: {err}')
            return
        log_frames(self._frames, self._scene.update(tree, sample.positions), sample.stamp_ns)

    def _forward(self, command: ClientCommand) -> None:  # in the server's thread
        with self._lock:
            pub = self._command_pubs.get(command.topic)
            if pub is None:
                qos = ros.QoSProfile(depth=1, reliability=ros.ReliabilityPolicy.RELIABLE,
                                     durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
                pub = self.create_publisher(messages.get(command.type_name), command.topic, qos)
                self._command_pubs[command.topic] = pub
            pub.publish(command.data)
        self.get_logger().info(f'published a client message to {command.topic}')

    def destroy_node(self) -> Any:
        """Stop the server (clients disconnected), then the node."""
        server = getattr(self, 'server', None)
        if server is not None:
            server.close()
        return super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run the view node until shut down (``ros2 run worm_view view``)."""
    return spin_node(ViewNode, args, refused=(ViewStartError,))

