"""A signal at start-up: while the modules import, and while a verb's node is being built."""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys

import pytest

from tests.support import ProcessGroup


#: The node module: the signal lands while it imports (after the entry point's guard).
HEAVY = '''
import os, signal
os.kill(os.getpid(), signal.{sig})
import worm_control.controller_node  # noqa
'''

BUILDING = '''
import os, signal, sys
from worm_common import ros
from worm_cli.cli import main

real_init = ros.init


def init_then_signal(**kwargs):
    real_init(**kwargs)
    os.kill(os.getpid(), signal.{sig})  # after init, while the verb's node is being built


ros.init = init_then_signal
sys.exit(main(['topic', 'pub', '--once', '/nothing', 'std_msgs/msg/String', '{{data: x}}']))
'''


#: How the process was started: a console script, or ``python -m worm_cli``.
STARTED = {
    'console script': "sys.exit(guarded('probe_heavy:main')())",
    'python -m worm_cli': "import runpy; runpy.run_module('worm_cli', run_name='__main__')",
}


@pytest.mark.parametrize('started', list(STARTED))
@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_signal_while_an_executable_imports_ends_it_by_that_signal_quietly(
        ros_env: dict[str, str], tmp_path: Path, sig: str, started: str) -> None:
    (tmp_path / 'probe_heavy.py').write_text(HEAVY.format(sig=sig))
    code = ('import os, signal, sys\n'
            'from worm_common.startup import guarded\n')
    if started == 'console script':
        code += STARTED[started]
    else:   # the worm command's module entry: its guard runs before the verbs import
        code += ("sys.argv = ['worm', 'run', 'x', 'y']\n"
                 "import worm_cli.verbs.run as r; r.main = lambda: __import__('probe_heavy')\n"
                 + STARTED[started])
    env = {**ros_env, 'PYTHONPATH': os.pathsep.join(
        [str(tmp_path), *filter(None, [ros_env.get('PYTHONPATH')])])}
    done = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                          text=True, timeout=30)
    assert done.returncode == -getattr(signal, sig), done.stderr
    assert done.stderr == '' and 'not reached' not in done.stdout


def test_importing_our_packages_changes_no_signal_handler(ros_env: dict[str, str]) -> None:
    """The guard runs from the entry points only: an import (in a test, a script) leaves SIGINT."""
    code = ("import signal, sys\n"
            "sys.argv[0] = 'controller'\n"
            "import worm_common, worm_common.startup, worm_control.entry_points, worm_cli\n"
            "import worm_control.controller_node, worm_bag\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    done = subprocess.run([sys.executable, '-c', code], env=ros_env, capture_output=True,
                          text=True, timeout=60)
    assert done.stdout.strip() == 'True', done.stderr


@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_signal_while_a_verb_builds_its_node_is_a_clean_stop(procs: ProcessGroup,
                                                               sig: str) -> None:
    proc = procs.start('pub', [sys.executable, '-c', BUILDING.format(sig=sig)])
    assert proc.wait(30) == 0, proc.output
    assert 'Traceback' not in proc.output and 'publisher' not in proc.output, proc.output
