"""``worm run`` and ``worm launch`` end to end, with a throw-away ament prefix."""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys
import textwrap

import pytest

from worm_cli.cli import build_parser
from worm_cli.errors import LaunchError
from worm_cli.launch.packages import find_package_prefix, find_package_share
from worm_cli.verbs.launch import resolve_launch_file, split_launch_arguments
from worm_cli.verbs.run import exec_command, find_executable, releases_sigint


ECHO = textwrap.dedent(f'''\
    #!{sys.executable}
    import sys
    print('args:', ' '.join(sys.argv[1:]), flush=True)
''')


@pytest.fixture
def prefix(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An install prefix holding package ``fake_pkg`` with executable ``echo_args``."""
    root = tmp_path / 'install'
    (root / 'share' / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (root / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'fake_pkg').touch()
    (root / 'share' / 'fake_pkg' / 'launch').mkdir(parents=True)
    script = root / 'lib' / 'fake_pkg' / 'echo_args'
    script.parent.mkdir(parents=True)
    script.write_text(ECHO)
    script.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(root))
    return root


def run_module(module: str, *args: str, timeout: float = 30) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', module, *args], capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, 'PYTHONUNBUFFERED': '1'})


def test_run_finds_console_scripts_of_a_distribution() -> None:
    found = find_executable('worm_cli', 'worm')
    assert found.entry_point == 'worm_cli.entry_points:worm'
    argv = exec_command(found, ['--ros-args', '-p', 'a:=1'])
    assert argv[0] == sys.executable and argv[1] == '-c'
    assert argv[3:] == ['--ros-args', '-p', 'a:=1']
    assert "sys.argv[0] = 'worm'" in argv[2]


def test_run_accepts_a_normalised_distribution_name() -> None:
    assert find_executable('worm-cli', 'worm').entry_point == 'worm_cli.entry_points:worm'


def test_run_lists_available_executables_when_one_is_missing() -> None:
    with pytest.raises(LaunchError, match=r"no executable 'nope' in package 'worm_cli'; "
                                          r'available: worm'):
        find_executable('worm_cli', 'nope')


def test_run_says_when_a_package_does_not_exist() -> None:
    with pytest.raises(LaunchError, match="package 'no_such_pkg' not found"):
        find_executable('no_such_pkg', 'x')


def test_run_finds_lib_executables_and_passes_ros_args_untouched(prefix: Path) -> None:
    assert find_executable('fake_pkg', 'echo_args').path == prefix / 'lib/fake_pkg/echo_args'
    done = run_module('worm_cli', 'run', 'fake_pkg', 'echo_args', '--user', '--ros-args',
                      '-p', 'a:=1', '-r', '__node:=n', '--log-level', 'debug', '-h')
    assert done.returncode == 0, done.stderr
    assert done.stdout == 'args: --user --ros-args -p a:=1 -r __node:=n --log-level debug -h\n'


def test_run_holds_sigint_across_exec_only_for_our_guarded_commands(prefix: Path) -> None:
    # A lib executable is not ours: it starts with SIGINT free (held, it could never stop).
    script = prefix / 'lib' / 'fake_pkg' / 'mask'
    script.write_text(f'#!{sys.executable}\nimport signal\n'
                      'print(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))\n')
    script.chmod(0o755)
    done = run_module('worm_cli', 'run', 'fake_pkg', 'mask')
    assert (done.returncode, done.stdout) == (0, 'False\n'), done.stderr
    assert not releases_sigint([str(script)])
    assert releases_sigint(exec_command(find_executable('worm_cli', 'worm'), []))


def test_cli_parser_keeps_everything_after_the_executable() -> None:
    args, extra = build_parser().parse_known_args(
        ['run', 'pkg', 'exe', '--ros-args', '-p', 'a:=1', '--log-level', 'debug', '--help'])
    assert (args.package, args.executable, extra) == ('pkg', 'exe', [])
    assert args.argv == ['--ros-args', '-p', 'a:=1', '--log-level', 'debug', '--help']
    assert args.accepts_extra is True


def test_package_share_comes_from_the_ament_index(prefix: Path) -> None:
    assert find_package_share('fake_pkg') == prefix / 'share' / 'fake_pkg'
    assert find_package_prefix('fake_pkg') == prefix


def test_package_share_falls_back_to_the_source_tree() -> None:
    share = find_package_share('worm_common')
    assert (share / 'package.xml').is_file()
    assert share.name == 'worm_common'


def test_launch_file_is_found_in_the_share_launch_directory(prefix: Path) -> None:
    launch_file = prefix / 'share' / 'fake_pkg' / 'launch' / 'demo.launch.yaml'
    launch_file.write_text('launch: []\n')
    assert resolve_launch_file('fake_pkg', 'demo.launch.yaml') == launch_file
    with pytest.raises(LaunchError, match="file 'other.launch.yaml' was not found"):
        resolve_launch_file('fake_pkg', 'other.launch.yaml')


def test_launch_arguments_must_be_name_value_pairs() -> None:
    assert split_launch_arguments(['a:=1', 'b:=x:=y']) == {'a': '1', 'b': 'x:=y'}
    with pytest.raises(LaunchError, match="malformed launch argument 'oops'"):
        split_launch_arguments(['oops'])


LAUNCH = textwrap.dedent('''\
    launch:
    - arg: {name: greeting, default: hi, description: what to say}
    - node:
        pkg: fake_pkg
        exec: echo_args
        name: first
        namespace: worm
        args: $(var greeting)
        param: [{name: rate, value: 5}]
    - node:
        pkg: fake_pkg
        exec: echo_args
        exec_name: second
        if: "false"
    ''')


def test_worm_launch_runs_nodes_through_worm_run(prefix: Path) -> None:
    launch_file = prefix / 'share' / 'fake_pkg' / 'launch' / 'demo.launch.yaml'
    launch_file.write_text(LAUNCH)
    done = run_module('worm_cli.cli', 'launch', 'fake_pkg', 'demo.launch.yaml',
                      'greeting:=hello')
    assert done.returncode == 0, done.stderr
    assert ('[echo_args-1] args: hello --ros-args -r __node:=first -r __ns:=/worm '
            '-p rate:=5\n') in done.stdout
    assert 'second' not in done.stdout


def test_worm_launch_print_and_show_args(prefix: Path, tmp_path: Path) -> None:
    launch_file = tmp_path / 'demo.launch.yaml'
    launch_file.write_text(LAUNCH)
    shown = run_module('worm_cli.cli', 'launch', str(launch_file), '--show-args')
    assert shown.returncode == 0, shown.stderr
    assert "'greeting':" in shown.stdout and "(default: 'hi')" in shown.stdout
    printed = run_module('worm_cli.cli', 'launch', '--print', str(launch_file), 'greeting:=x')
    assert printed.returncode == 0, printed.stderr
    assert 'lib/fake_pkg/echo_args x --ros-args' in printed.stdout


def test_unknown_launch_arguments_are_refused_with_the_closest_name(tmp_path: Path) -> None:
    launch_file = tmp_path / 'demo.launch.yaml'
    launch_file.write_text(LAUNCH)
    done = run_module('worm_cli.cli', 'launch', '--print', str(launch_file), 'greting:=x',
                      'zzz:=1')
    assert done.returncode == 2, done.stderr
    assert done.stdout == ''
    assert ("unknown launch argument(s) 'greting' (did you mean 'greeting'?), 'zzz'; the file "
            'declares: greeting') in done.stderr


@pytest.mark.parametrize('flag', ['--show-args', '--print'])
def test_output_into_a_closed_pipe_ends_quietly(tmp_path: Path, flag: str) -> None:
    launch_file = tmp_path / 'demo.launch.yaml'
    launch_file.write_text(LAUNCH)
    read_end, write_end = os.pipe()
    os.close(read_end)  # `| head` that has already exited: every write fails with EPIPE
    try:
        done = subprocess.run([sys.executable, '-m', 'worm_cli.cli', 'launch', str(launch_file),
                               flag], stdout=write_end, stderr=subprocess.PIPE, text=True,
                              timeout=30)
    finally:
        os.close(write_end)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ''


def test_run_without_an_executable_lists_the_packages_executables() -> None:
    for module in ('worm_cli.cli', 'worm_cli'):
        done = run_module(module, 'run', 'worm_cli')
        assert done.returncode == 2, done.stderr
        assert done.stderr == "worm run: error: no executable given; package 'worm_cli' has: " \
                              'worm\n'
