"""The recorder's ROS source (worm_bag.runtime_source): its failures, and no DDS in worm_bag."""

from __future__ import annotations

import ast
import json
import os
from pathlib import Path
import subprocess
import sys

from tests.support import install_closure, ProcessGroup


ROOT = Path(__file__).resolve().parents[1]


SCRIPT = '''
from worm_bag.errors import BagError
from worm_bag.runtime_source import RuntimeSource
from worm_common import messages, ros
from worm_dds.context import get_default_context

source = RuntimeSource('recorder')
node = ros.Node('talker')
pub = node.create_publisher(messages.JointState, '/boom', 10)
context = get_default_context()
found = []
assert context.wait_for(lambda: found.extend(t for t in source.topics() if t.name == '/boom')
                        or found, 20), 'no /boom'


def fail(topic, data, stamp):
    raise ValueError('a callback failed')


source.subscribe(found[0], fail)
assert context.wait_for(lambda: pub.get_subscription_count() > 0, 20, (pub._writer,))
pub.publish(messages.JointState(name=['joint_1'], position=[0.0]))
failure = []


def failed():
    try:
        source.topics()
    except BagError as err:
        failure.append(err)
    return bool(failure)


context.wait_for(failed, 5)
print('failure:', failure[0] if failure else 'none: the recorder went on without a word')
source.close()
node.destroy_node()
'''


def test_a_failed_subscription_thread_stops_the_recording_with_its_reason(
        procs: ProcessGroup) -> None:
    # The script reaches into the DDS backend (its writer, its context): run it there.
    proc = procs.start('source', [sys.executable, '-c', SCRIPT], WORM_RUNTIME='dds')
    line = proc.wait_for(r'^failure: ', timeout=40).string
    assert 'recording stopped: the subscription thread failed: ValueError: a callback failed' \
        in line, proc.output
    assert proc.wait() == 0, proc.output


#: What worm_bag may take from the built-in runtime: the message definitions, not its DDS.
DEFINITIONS = ('worm_dds.typestore',)


def test_no_worm_bag_module_imports_dds() -> None:
    found = []
    for path in sorted((ROOT / 'src' / 'worm_bag' / 'worm_bag').rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ''] if isinstance(node, ast.ImportFrom) else [])
            found += [f'{path.name}: {n}' for n in names
                      if n.split('.')[0] in ('cyclonedds', 'rclpy')
                      or (n.split('.')[0] == 'worm_dds' and n not in DEFINITIONS)]
    assert not found, found


BLOCKED = '''
import importlib, json, pkgutil, sys
sys.modules['cyclonedds'] = None  # import cyclonedds raises ImportError
sys.modules['rclpy'] = None
import worm_bag
failed = {}
for info in pkgutil.walk_packages(worm_bag.__path__, 'worm_bag.'):
    try:
        importlib.import_module(info.name)
    except Exception as err:
        failed[info.name] = repr(err)
definitions = ('worm_dds.typestore', 'worm_dds.errors', 'worm_dds.action_interfaces')
loaded = sorted(m for m in sys.modules if m == 'worm_common.ros'
                or m.startswith('worm_dds.') and m not in definitions)
from worm_common.errors import RuntimeBackendError
from worm_bag.runtime_source import RuntimeSource
try:
    RuntimeSource('recorder')
    made = 'made'
except RuntimeBackendError as err:
    made = str(err)
print(json.dumps({'failed': failed, 'made': made, 'runtime_loaded': loaded}))
'''


def test_every_worm_bag_module_imports_with_cyclonedds_and_rclpy_blocked() -> None:
    env = {k: v for k, v in os.environ.items() if k != 'WORM_RUNTIME'}
    out = subprocess.run([sys.executable, '-c', BLOCKED], capture_output=True, text=True,
                         timeout=120, check=True, env=env)
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert found['failed'] == {}
    assert found['runtime_loaded'] == []
    # Only making a source loads the runtime, and it says what is missing.
    assert 'the built-in runtime needs cyclonedds' in found['made']


#: What the analysis of runs needs and a robot computer that only records does not.
ANALYSIS_ONLY = ('pybullet', 'scipy', 'matplotlib')


def test_recording_installs_no_pybullet_scipy_or_matplotlib() -> None:
    installed = install_closure('worm_bag')
    assert {'worm_bag', 'rosbags', 'worm_common'} <= installed
    assert not installed & {*ANALYSIS_ONLY, 'worm_sim', 'worm_analysis'}, sorted(installed)


def test_every_worm_bag_module_and_record_imports_without_the_analysis_libraries() -> None:
    code = ('import importlib, pkgutil, sys\n'
            + ''.join(f'sys.modules[{m!r}] = None\n' for m in ANALYSIS_ONLY)
            + 'import worm_bag\n'
            'for info in pkgutil.walk_packages(worm_bag.__path__, "worm_bag."):\n'
            '    importlib.import_module(info.name)\n'
            'import worm_cli.cli\n'
            'worm_cli.cli.build_parser().parse_args(["bag", "record", "--all"])\n'
            'print("ok")')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120)
    assert out.stdout.strip() == 'ok', out.stderr
