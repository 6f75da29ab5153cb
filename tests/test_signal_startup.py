"""A signal at start-up: while the modules import, and while a verb's node is being built."""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest

from tests.support import ProcessGroup


IMPORTING = '''
import os, signal, sys
{as_started}
import worm_common                   # first import of every worm executable
os.kill(os.getpid(), signal.{sig})
import worm_control.controller_node  # still importing when the signal lands
print('not reached')
'''

BUILDING = '''
import os, signal, sys
from worm_common import ros
from worm_common.cli import main

real_init = ros.init


def init_then_signal(**kwargs):
    real_init(**kwargs)
    os.kill(os.getpid(), signal.{sig})  # after init, while the verb's node is being built


ros.init = init_then_signal
sys.exit(main(['topic', 'pub', '--once', '/nothing', 'std_msgs/msg/String', '{{data: x}}']))
'''


#: How the process was started, as worm_common.startup sees it.
STARTED = {
    'console script': "sys.argv[0] = 'controller'",
    'python -m worm_common.cli': "sys.orig_argv = [sys.executable, '-m', 'worm_common.cli']",
}


@pytest.mark.parametrize('started', list(STARTED))
@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_signal_while_an_executable_imports_ends_it_by_that_signal_quietly(
        ros_env: dict[str, str], sig: str, started: str) -> None:
    code = IMPORTING.format(sig=sig, as_started=STARTED[started])
    done = subprocess.run([sys.executable, '-c', code], env=ros_env, capture_output=True,
                          text=True, timeout=30)
    assert done.returncode == -getattr(signal, sig), done.stderr
    assert done.stderr == '' and 'not reached' not in done.stdout


@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_signal_while_a_verb_builds_its_node_is_a_clean_stop(procs: ProcessGroup,
                                                               sig: str) -> None:
    proc = procs.start('pub', [sys.executable, '-c', BUILDING.format(sig=sig)])
    assert proc.wait(30) == 0, proc.output
    assert 'Traceback' not in proc.output and 'publisher' not in proc.output, proc.output
