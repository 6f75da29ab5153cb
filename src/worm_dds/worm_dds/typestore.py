"""
Message definitions: ROS 2 Jazzy's standard types and worm_msgs from its .msg files.

One type store serves the DDS backend (classes and type hashes), the bag tools (serialisation,
stored definitions) and the CLI. The worm_msgs definitions are read from, in order: the ament
index (``$AMENT_PREFIX_PATH/share/worm_msgs/msg``), this package's data (copied by its build), and
the source tree (editable installs).
"""

from __future__ import annotations

from functools import lru_cache
import os
from pathlib import Path

from rosbags.typesys import get_types_from_msg, Stores
from rosbags.typesys import get_typestore as _rosbags_typestore
from rosbags.typesys.store import Typestore

from worm_common.type_names import normalize_type_name
from worm_dds.action_interfaces import action_definitions, action_files
from worm_dds.errors import InterfaceError


__all__ = ['SERVICES', 'WORM_MSGS', 'msg_dir', 'typestore', 'dds_type_name']

#: The messages of worm_msgs, in dependency order.
WORM_MSGS = ('ControlComponent', 'ControllerState', 'GaitCommand', 'GaitStatus', 'ServoState',
             'ServoStates', 'TwinDivergence')


#: The parameter services of rcl_interfaces (rosbags' store has no services): request and
#: response of each, as their .srv files define them.
PARAMETER_SERVICES = {
    'DescribeParameters': ('string[] names', 'rcl_interfaces/ParameterDescriptor[] descriptors'),
    'GetParameters': ('string[] names', 'rcl_interfaces/ParameterValue[] values'),
    'GetParameterTypes': ('string[] names', 'uint8[] types'),
    'ListParameters': ('uint64 DEPTH_RECURSIVE=0\nstring[] prefixes\nuint64 depth',
                       'rcl_interfaces/ListParametersResult result'),
    'SetParameters': ('rcl_interfaces/Parameter[] parameters',
                      'rcl_interfaces/SetParametersResult[] results'),
    'SetParametersAtomically': ('rcl_interfaces/Parameter[] parameters',
                                'rcl_interfaces/SetParametersResult result'),
}

#: Other services the nodes offer (``pkg/srv/Name``: request and response, as their .srv files).
SERVICES = {
    'std_srvs/srv/SetBool': ('bool data', 'bool success\nstring message'),
    'std_srvs/srv/Trigger': ('', 'bool success\nstring message'),
}


def _candidates() -> list[Path]:
    dirs = [Path(prefix) / 'share' / 'worm_msgs' / 'msg'
            for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if prefix]
    here = Path(__file__).resolve().parent
    dirs.append(here / 'interfaces' / 'worm_msgs' / 'msg')
    dirs.append(here.parent.parent / 'worm_msgs' / 'msg')
    return dirs


def msg_dir() -> Path:
    """The folder holding worm_msgs' .msg files; InterfaceError if none is found."""
    tried = _candidates()
    for path in tried:
        if all((path / f'{name}.msg').is_file() for name in WORM_MSGS):
            return path
    raise InterfaceError(
        'worm_msgs .msg files not found; looked in: ' + ', '.join(str(p) for p in tried))


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """ROS 2 Jazzy's type store with worm_msgs registered."""
    store = _rosbags_typestore(Stores.ROS2_JAZZY)
    folder = msg_dir()
    types = {}
    for name in WORM_MSGS:
        text = (folder / f'{name}.msg').read_text(encoding='utf-8')
        types.update(get_types_from_msg(text, f'worm_msgs/msg/{name}'))
    services = {f'rcl_interfaces/srv/{name}': texts for name, texts in PARAMETER_SERVICES.items()}
    for name, texts in {**services, **SERVICES}.items():
        pkg, _, base = name.split('/')
        for part, text in zip(('Request', 'Response'), texts, strict=True):
            parsed = get_types_from_msg(text, f'{pkg}/msg/{base}_{part}')
            types[f'{name}_{part}'] = next(iter(parsed.values()))
    types.update(action_definitions(action_files(folder.parent / 'action', 'worm_msgs')))
    store.register(types)
    return store


def dds_type_name(name: str) -> str:
    """``sensor_msgs/msg/JointState`` -> ``sensor_msgs::msg::dds_::JointState_``."""
    pkg, kind, base = normalize_type_name(name).split('/')
    return f'{pkg}::{kind}::dds_::{base}_'
