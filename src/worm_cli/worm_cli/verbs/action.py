"""
``worm action list | info | send_goal``: the ``ros2 action`` subset, on the active runtime.

Actions are found in the graph by their topics (``<action>/_action/feedback`` of type
``pkg/action/Name_FeedbackMessage``), so ``list`` and ``info`` see servers and clients on either
DDS vendor. ``send_goal`` needs the action's services, which do not cross vendors (Fast DDS
carries a request's id out of band, Cyclone in the payload): as ``worm param`` does, it reads
the vendor of the server's participant (its status writer's GID) and, where it is the other one,
runs itself again on the runtime that speaks it, saying so on stderr. See docs/actions.md.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from typing import Any
import uuid

import yaml

from worm_cli.errors import WormError


__all__ = ['register']

#: How long a running server takes to show in the graph [s], by runtime.
DISCOVERY_S = {'dds': 2.0, 'rclpy': 3.0}
#: GoalStatus values by name.
STATUS_NAMES = ('UNKNOWN', 'ACCEPTED', 'EXECUTING', 'CANCELING', 'SUCCEEDED', 'CANCELED',
                'ABORTED')
_FAST_DDS, _CYCLONE_DDS = b'\x01\x0f', b'\x01\x10'
_VENDOR_NAMES = {_FAST_DDS: 'Fast DDS', _CYCLONE_DDS: 'Cyclone DDS'}
_RUNTIME_OF_VENDOR = {_FAST_DDS: 'rclpy', _CYCLONE_DDS: 'dds'}
_FEEDBACK_SUFFIX, _FEEDBACK_TYPE = '/_action/feedback', '_FeedbackMessage'


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm action``."""
    parser = sub.add_parser('action', help='list actions, show one, send a goal')
    verbs = parser.add_subparsers(dest='action_verb', metavar='SUBCOMMAND', required=True)
    p = verbs.add_parser('list', help='the actions in the graph')
    p.add_argument('-t', '--show-types', action='store_true', help='with their types')
    p.set_defaults(func=_list)
    p = verbs.add_parser('info', help="an action's servers and clients")
    p.add_argument('action_name', help='e.g. /worm/walk')
    p.add_argument('-t', '--show-types', action='store_true', help='with the type')
    p.set_defaults(func=_info)
    p = verbs.add_parser('send_goal', help='send a goal, print its result')
    p.add_argument('action_name', help='e.g. /worm/walk')
    p.add_argument('action_type', help='e.g. worm_msgs/action/Walk')
    p.add_argument('goal', nargs='?', default='{}', help="the goal's fields as YAML")
    p.add_argument('-f', '--feedback', action='store_true', help='print the feedback')
    p.add_argument('--timeout', type=float, default=None,
                   help='longest wait for the server and then for the result [s]')
    p.set_defaults(func=_send_goal)
    for p in verbs.choices.values():
        p.add_argument('--wait', type=float, default=None,
                       help='discovery wait [s] (default: 3 on rclpy, 2 on the built-in runtime)')


class _Session:
    """A hidden node of ours on the active runtime."""

    def __init__(self) -> None:
        from worm_common import ros
        ros.init(args=[])
        self.ros = ros
        self.node = ros.Node(f'_worm_action_{os.getpid()}', start_parameter_services=False)

    def close(self) -> None:
        self.node.destroy_node()
        self.ros.try_shutdown()

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0 and self.ros.ok():
            self.ros.spin_once(self.node, timeout_sec=min(left, 0.1))

    def discover(self, wait: float | None) -> None:
        self.spin_for(DISCOVERY_S[self.ros.BACKEND] if wait is None else wait)

    def actions(self) -> dict[str, str]:
        """``{action name: type}`` of the feedback topics in the graph."""
        found = {}
        for topic, types in self.node.get_topic_names_and_types():
            if topic.endswith(_FEEDBACK_SUFFIX) and types and \
                    types[0].endswith(_FEEDBACK_TYPE):
                found[topic[:-len(_FEEDBACK_SUFFIX)]] = types[0][:-len(_FEEDBACK_TYPE)]
        return found


def _absolute(name: str) -> str:
    return name if name.startswith('/') else '/' + name


def _fq(info: Any) -> str:
    ns = info.node_namespace.rstrip('/')
    return f'{ns}/{info.node_name}'


def _list(args: argparse.Namespace) -> int:
    s = _Session()
    try:
        s.discover(args.wait)
        for name, type_name in sorted(s.actions().items()):
            print(f'{name} [{type_name}]' if args.show_types else name)
    finally:
        s.close()
    return 0


def _info(args: argparse.Namespace) -> int:
    name = _absolute(args.action_name)
    s = _Session()
    try:
        s.discover(args.wait)
        type_name = s.actions().get(name, '')
        servers = s.node.get_publishers_info_by_topic(f'{name}/_action/status')
        clients = s.node.get_subscriptions_info_by_topic(f'{name}{_FEEDBACK_SUFFIX}')
    finally:
        s.close()
    if not servers and not clients:
        raise WormError(f'action {name} not found (no server or client in the graph)')
    suffix = f' [{type_name}]' if args.show_types and type_name else ''
    print(f'Action: {name}')
    print(f'Action clients: {len(clients)}')
    for info in clients:
        print(f'    {_fq(info)}{suffix}')
    print(f'Action servers: {len(servers)}')
    for info in servers:
        print(f'    {_fq(info)}{suffix}')
    return 0


def _server_vendor(s: _Session, name: str) -> bytes | None:
    infos = s.node.get_publishers_info_by_topic(f'{name}/_action/status')
    return bytes(infos[0].endpoint_gid[:2]) if infos else None


def _own_vendor(s: _Session) -> bytes | None:
    if s.ros.BACKEND == 'dds':
        return _CYCLONE_DDS
    rmw = s.ros.runtime_info()['rmw']
    return {'rmw_fastrtps_cpp': _FAST_DDS, 'rmw_cyclonedds_cpp': _CYCLONE_DDS}.get(rmw)


def _run_on(runtime: str, vendor: str, name: str) -> int:
    """This ``worm action`` command again, on ``runtime``; its exit status."""
    import subprocess
    if os.environ.get('WORM_ACTION_HANDED_OVER'):
        raise WormError(f'the server of {name} runs on {vendor}, and so does not answer here')
    print(f'action {name} is served on {vendor}: sending the goal on the {runtime} runtime',
          file=sys.stderr, flush=True)
    env = dict(os.environ, WORM_RUNTIME=runtime, WORM_ACTION_HANDED_OVER='1')
    return subprocess.run([sys.executable, '-m', 'worm_cli', *sys.argv[1:]], env=env,
                          check=False).returncode


def _yaml(msg: Any) -> str:
    from worm_dds.msgdict import to_dict
    data = to_dict(msg)
    for key, value in data.items():     # yaml.safe_dump writes nan as .nan: keep ros2's 'nan'
        if isinstance(value, float) and math.isnan(value):
            data[key] = 'nan'
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None).rstrip()
    return '\n'.join(f'    {line}' for line in text.splitlines())


def _goal(action_type: Any, text: str) -> Any:
    from worm_dds.msgdict import from_dict
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise WormError(f'the goal is not valid YAML: {text!r}: {err}') from err
    if data is not None and not isinstance(data, dict):
        raise WormError(f'the goal must be a mapping of fields, not {text!r}')
    return from_dict(action_type.Goal, data)


def _spin_until(s: _Session, future: Any, end: float | None, what: str) -> Any:
    while not future.done():
        if not s.ros.ok():
            raise WormError(f'interrupted while waiting for {what}')
        if end is not None and time.monotonic() > end:
            raise WormError(f'no {what} within the timeout')
        s.ros.spin_once(s.node, timeout_sec=0.1)
    return future.result()


def _send_goal(args: argparse.Namespace) -> int:
    from worm_common import messages
    name = _absolute(args.action_name)
    action_type = messages.get(args.action_type)
    goal = _goal(action_type, args.goal)
    s = _Session()
    try:
        client = s.ros.ActionClient(s.node, action_type, name)
        print('Waiting for an action server to become available...', flush=True)
        end = None if args.timeout is None else time.monotonic() + args.timeout
        wait = DISCOVERY_S[s.ros.BACKEND] if args.wait is None else args.wait
        deadline = time.monotonic() + (args.timeout if args.timeout is not None else wait)
        while True:     # a server of the other vendor matches too: its vendor first
            vendor, own = _server_vendor(s, name), _own_vendor(s)
            if vendor is not None and own is not None and vendor != own:
                runtime = _RUNTIME_OF_VENDOR.get(vendor)
                label = _VENDOR_NAMES.get(vendor, vendor.hex('.'))
                if runtime is None or runtime == s.ros.BACKEND:
                    raise WormError(f'the server of {name} runs on {label}, whose services '
                                    'this runtime cannot call')
                s.close()
                return _run_on(runtime, label, name)
            if vendor is not None and client.server_is_ready():
                break
            if time.monotonic() > deadline:
                waited = args.timeout if args.timeout is not None else wait
                raise WormError(f'action server {name} not found within {waited:g} s')
            s.ros.spin_once(s.node, timeout_sec=0.1)
        print('Sending goal:')
        print(_yaml(goal), flush=True)

        def feedback(msg: Any) -> None:
            print('Feedback:')
            print(_yaml(msg.feedback), flush=True)
        handle = _spin_until(s, client.send_goal_async(
            goal, feedback_callback=feedback if args.feedback else None), end, 'goal response')
        if not handle.accepted:
            print('Goal was rejected.', flush=True)
            return 1
        goal_id = uuid.UUID(bytes=bytes(bytearray(handle.goal_id.uuid))).hex
        print(f'Goal accepted with ID: {goal_id}\n', flush=True)
        try:
            response = _spin_until(s, handle.get_result_async(), end, 'result')
        except KeyboardInterrupt:
            print('Canceling goal...', flush=True)
            _spin_until(s, handle.cancel_goal_async(), time.monotonic() + 5.0, 'cancel answer')
            response = _spin_until(s, handle.get_result_async(), time.monotonic() + 30.0,
                                   'result')
        print('Result:')
        print(_yaml(response.result))
        status = STATUS_NAMES[response.status] if 0 <= response.status < 7 else response.status
        print(f'\nGoal finished with status: {status}', flush=True)
        return 0 if response.status == 4 else 1
    finally:
        if s.ros.ok():
            s.close()
