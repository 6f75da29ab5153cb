"""Where Jazzy's wheels exist, the venv of ./dev runs the nodes on rclpy; the verbs say which."""

from __future__ import annotations

import json
import os
from pathlib import Path
import platform
import subprocess
import sys

import pytest

from worm_common import ros


ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
WHEELS_HERE = (platform.system() == 'Linux' and platform.machine() == 'x86_64'
               and (3, 10) <= sys.version_info[:2] <= (3, 13))
IN_DEV_VENV = Path(sys.prefix).resolve() == (ROOT / '.venv').resolve()


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != 'WORM_RUNTIME'}
    return {**env, **extra}


@pytest.mark.skipif(not (WHEELS_HERE and IN_DEV_VENV),
                    reason='the PyPI wheels exist only for CPython 3.10-3.13 on Linux x86_64; '
                           'this is not the venv of ./dev')
def test_the_dev_venv_runs_the_nodes_on_rclpy_where_the_wheels_exist() -> None:
    failed = ROOT / '.venv' / '.worm-ros-failed'
    why = failed.read_text() if failed.is_file() else ''
    assert ros.rclpy_missing() is None, f'{ros.rclpy_missing()}; {why}'
    out = subprocess.run([str(BIN / 'worm'), '--version'], env=_env(), capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert ' on rclpy 7.1.6 (rmw_fastrtps_cpp)' in out.stdout, out.stdout


@pytest.mark.parametrize('runtime', ['rclpy', 'dds'])
def test_worm_doctor_names_the_runtime_it_would_use(runtime: str) -> None:
    if runtime == 'rclpy' and ros.rclpy_missing() is not None:
        pytest.skip(ros.rclpy_missing() or '')
    out = subprocess.run([str(BIN / 'worm'), 'doctor', '--json'],
                         env=_env(WORM_RUNTIME=runtime), capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info['runtime'] == runtime
    if runtime == 'rclpy':
        assert info['rmw'] == 'rmw_fastrtps_cpp' or info['rmw'].startswith('rmw_')
    else:
        assert info['version'].startswith('cyclonedds ')


def test_an_unknown_executor_is_refused_by_name() -> None:
    if ros.rclpy_missing() is not None:
        pytest.skip(ros.rclpy_missing() or '')
    code = 'from worm_common import ros; ros.node_executor()'
    out = subprocess.run([sys.executable, '-c', code],
                         env=_env(WORM_RUNTIME='rclpy', WORM_EXECUTOR='fast'),
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0
    assert "WORM_EXECUTOR='fast': expected events or single" in out.stderr
