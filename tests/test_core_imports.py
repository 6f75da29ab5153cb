"""
The layers: description ← cores ← node kit ← nodes; the built-in runtime and the CLI beside.

Every pure core imports with rclpy and cyclonedds unavailable, and the cores of gait, control,
sim and driver import without the node kit (worm_common) at all; the node kit imports neither
cyclonedds nor rosbags, and only the built-in runtime (worm_dds) imports cyclonedds; the runtime
says why it can't load.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
import subprocess
import sys

import pytest

from tests.support import install_closure


SRC = Path(__file__).resolve().parent.parent / 'src'
#: Modules allowed to need ROS or DDS: node files, the runtime, and CLI verbs that start it.
#: (worm_bringup.demo_monitor: the node `worm demo` runs in its own process, no executable.)
RUNTIME = ('worm_dds', 'worm_common.ros', 'worm_common.messages', 'worm_common.node_main',
           'worm_bringup.demo_monitor')

BLOCKER = '''
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ('rclpy', 'cyclonedds'):
            raise ImportError(f'{name} is blocked for this test')
        return None
sys.meta_path.insert(0, Block())
'''


#: Node glue beside the cores: node files, their message/parameter glue, CLI verbs.
GLUE_SUFFIXES = ('_node', '_msgs', '_messages', '_params', '_main', '_server', 'entry_points')
#: Packages whose cores build on worm_description alone.
LAYERED = ('worm_gait', 'worm_control', 'worm_sim', 'worm_driver')


def _core_modules(packages: tuple[str, ...] | None = None) -> list[str]:
    names = []
    for pkg_dir in sorted(SRC.iterdir()):
        if packages is not None and pkg_dir.name not in packages:
            continue
        package = pkg_dir / pkg_dir.name
        if not (package / '__init__.py').is_file():
            continue
        for path in sorted(package.rglob('*.py')):
            rel = path.relative_to(pkg_dir).with_suffix('')
            module = '.'.join(rel.parts).removesuffix('.__init__')
            if path.name.endswith(('_node.py', '_server.py')) or module.startswith(RUNTIME):
                continue
            names.append(module)
    return names


def test_every_core_module_imports_without_rclpy_and_cyclonedds() -> None:
    modules = _core_modules()
    assert len(modules) > 20
    code = BLOCKER + ''.join(f'import {m}\n' for m in modules) + "print('ok')"
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == 'ok'


def _is_glue(module: str) -> bool:
    parts = module.split('.')
    return (parts[-1].endswith(GLUE_SUFFIXES) or 'verbs' in parts
            or parts[-2:] == ['virtual', 'cli'])


def test_cores_import_without_the_runtime() -> None:
    modules = [m for m in _core_modules(LAYERED) if not _is_glue(m)]
    assert len(modules) > 40
    blocker = BLOCKER.replace("('rclpy', 'cyclonedds')", "('rclpy', 'cyclonedds', 'worm_common')")
    code = blocker + ''.join(f'import {m}\n' for m in modules) + "print('ok')"
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == 'ok'


def test_description_depends_on_nothing_of_ours() -> None:
    code = (BLOCKER.replace("('rclpy', 'cyclonedds')",
                            "('rclpy', 'cyclonedds', 'worm_common', 'worm_gait', 'scipy')")
            + 'import worm_description.robot, worm_description.errors, worm_description.health\n'
            + "print('ok')")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout.strip() == 'ok', result.stderr


@pytest.mark.parametrize(('forced', 'expected'), [
    ('rclpy', 'WORM_RUNTIME=rclpy but rclpy does not import'),
    ('dds', 'the built-in runtime needs cyclonedds'),
    ('zenoh', "WORM_RUNTIME='zenoh': expected rclpy or dds"),
])
def test_forced_runtime_that_cannot_load_fails_with_a_reason(forced: str, expected: str) -> None:
    code = BLOCKER + 'import worm_common.ros\n'
    env = {'WORM_RUNTIME': forced, 'PATH': '/usr/bin:/bin'}
    if 'PYTHONPATH' in os.environ:  # a sourced colcon workspace puts worm_common there
        env['PYTHONPATH'] = os.environ['PYTHONPATH']
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60, env=env)
    assert result.returncode != 0
    assert expected in result.stderr


@pytest.mark.skipif(importlib.util.find_spec('rclpy') is not None, reason='rclpy is installed')
def test_default_runtime_without_rclpy_is_the_dds_backend() -> None:
    result = subprocess.run(
        [sys.executable, '-c', 'import worm_common.ros as r; print(r.BACKEND)'],
        capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == 'dds', result.stderr


@pytest.mark.parametrize('package', LAYERED)
def test_core_packages_install_without_the_runtime(package: str) -> None:
    """pip: worm_common (and with it cyclonedds) is only the node extra of a core package."""
    import ast
    setup = ast.parse((SRC / package / 'setup.py').read_text(encoding='utf-8'))
    call = next(n for n in ast.walk(setup) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', '') == 'setup')
    keywords = {k.arg: ast.literal_eval(k.value) for k in call.keywords
                if k.arg in ('install_requires', 'extras_require')}
    requires = [r.split('>')[0].split('<')[0].strip() for r in keywords['install_requires']]
    assert 'worm_description' in requires
    assert 'worm_common' not in requires and 'cyclonedds' not in requires
    assert keywords['extras_require']['node'] == ['worm_common']


#: The node kit, and the other packages that the nodes need installed.
NODE_DISTRIBUTIONS = ('worm_common', 'worm_description', *LAYERED)


@pytest.mark.parametrize('dist', NODE_DISTRIBUTIONS)
def test_the_nodes_install_without_the_built_in_runtime(dist: str) -> None:
    installed = install_closure(dist)
    assert dist in installed
    assert not installed & {'worm_dds', 'worm_cli', 'cyclonedds', 'rosbags'}, sorted(installed)


def _node_kit_modules() -> list[str]:
    package = SRC / 'worm_common' / 'worm_common'
    return sorted(f'worm_common.{p.stem}' for p in package.glob('*.py') if p.stem != '__init__')


def test_the_node_kit_imports_neither_cyclonedds_nor_rosbags() -> None:
    """Where rclpy runs the nodes, every node-kit module loads without DDS or rosbags."""
    modules = _node_kit_modules()
    assert 'worm_common.ros' in modules and len(modules) >= 9
    blocked = ('cyclonedds', 'rosbags', 'worm_dds', 'worm_cli')
    if importlib.util.find_spec('rclpy') is None:  # the runtime seam then needs worm_dds
        modules = [m for m in modules if m not in ('worm_common.ros', 'worm_common.messages',
                                                    'worm_common.node_main')]
    code = (BLOCKER.replace("('rclpy', 'cyclonedds')", repr(blocked))
            + ''.join(f'import {m}\n' for m in modules)
            + f'print(sorted(m for m in sys.modules if m.split(".")[0] in {blocked!r}))')
    env = {k: v for k, v in os.environ.items() if k != 'WORM_RUNTIME'}
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'


def test_only_the_built_in_runtime_imports_cyclonedds() -> None:
    import ast
    found = []
    for path in sorted(SRC.rglob('*.py')):
        if path.is_relative_to(SRC / 'worm_dds') or '/test/' in str(path):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ''] if isinstance(node, ast.ImportFrom) else [])
            found += [f'{path.relative_to(SRC)}: {n}' for n in names
                      if n.split('.')[0] == 'cyclonedds']
    assert not found, found
