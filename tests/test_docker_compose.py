"""
docker/compose.yaml and the compose commands of the READMEs hold together with the tree.

They start launch files that exist, with arguments they declare, whose nodes are console scripts
the packages declare; a serial port handed to a node is a device of its container; the
containers run headless; the build context holds what the Dockerfile copies. Static checks: no
Docker engine is needed (tests/container_files.py reads the files).
"""

from __future__ import annotations

import shlex
from typing import Any

import pytest

from tests.container_files import (
    code_blocks,
    commands,
    COMPOSE_FILE,
    compose_services,
    console_scripts,
    defines,
    DOCKER,
    dockerfile,
    is_prefix,
    readme_text,
    ROOT,
    split_commands,
    SRC,
)
from worm_cli.launch import find_package_prefix, find_package_share, load_launch_file
from worm_cli.launch.actions import LaunchPlan, ParamValueArg
from worm_cli.launch.substitutions import SubstitutionContext


def _readme_compose_runs() -> list[tuple[str, list[str]]]:
    """(README, argv) of every `docker compose` command in the READMEs."""
    out = []
    for readme in (ROOT / 'README.md', DOCKER / 'README.md'):
        for block in code_blocks(readme.read_text(encoding='utf-8')):
            out += [(readme.relative_to(ROOT).as_posix(), argv) for argv, _ in commands(block)
                    if argv[:2] == ['docker', 'compose']]
    return out


def _parse_compose_run(argv: list[str]) -> tuple[str, set[str], str, list[str]]:
    """(file, profiles, subcommand, rest) of a `docker compose` command line."""
    words, file, profiles = argv[2:], '', set()
    while words and words[0].startswith('-'):
        option, value, words = words[0], words[1], words[2:]
        if option == '-f':
            file = value
        elif option == '--profile':
            profiles.add(value)
    return file, profiles, words[0], words[1:]


def _ros_commands() -> list[tuple[str, str, list[str]]]:
    """(where, service, argv) of every ros2 command a service or a README runs in a container."""
    out = [(f'compose {name}', name, service['command'])
           for name, service in compose_services().items()]
    for where, argv in _readme_compose_runs():
        _, _, sub, rest = _parse_compose_run(argv)
        if sub == 'run':
            rest = [w for w in rest if w != '--rm']
            if len(rest) > 1:
                out.append((where, rest[0], rest[1:]))
    return [c for c in out if c[2][0] == 'ros2']


def _plan(argv: list[str]) -> LaunchPlan:
    context = SubstitutionContext(find_share=find_package_share, find_prefix=find_package_prefix)
    package, file = argv[2], argv[3]
    arguments = dict(a.split(':=', 1) for a in argv[4:])
    return load_launch_file(SRC / package / 'launch' / file, arguments, context=context)


ROS_COMMANDS = _ros_commands()
_IDS = [f'{where}: {" ".join(argv[1:4])}' for where, _, argv in ROS_COMMANDS]


def test_readme_compose_commands_name_the_file_its_profiles_and_services() -> None:
    services = compose_services()
    runs = _readme_compose_runs()
    assert runs
    for where, argv in runs:
        file, profiles, sub, rest = _parse_compose_run(argv)
        assert file == COMPOSE_FILE and (ROOT / file).is_file(), (where, argv)
        for profile in profiles:
            assert any(profile in s.get('profiles', []) for s in services.values()), (where,
                                                                                       profile)
        if sub == 'run':
            assert [w for w in rest if w != '--rm'][0] in services, (where, argv)
        else:
            assert sub == 'up' and profiles, (where, argv)


def test_compose_shell_services_run_what_the_readme_says() -> None:
    # README.md: `docker compose -f docker/compose.yaml run --rm test   # colcon test`
    services, checked = compose_services(), 0
    for block in code_blocks(readme_text()):
        for argv, comment in commands(block):
            if argv[:2] != ['docker', 'compose'] or not comment:
                continue
            _, _, sub, rest = _parse_compose_run(argv)
            command = services[[w for w in rest if w != '--rm'][0]]['command'] if (
                sub == 'run') else []
            if command[:2] == ['bash', '-c']:
                said = shlex.split(comment)
                assert any(is_prefix(said, a) for a in split_commands(command[2])), (comment,
                                                                                   command)
                checked += 1
    assert checked, 'the README says of no shell service what it runs'


@pytest.mark.parametrize(('where', 'service', 'argv'), ROS_COMMANDS, ids=_IDS)
def test_container_launches_name_files_that_exist_with_arguments_they_declare(
        where: str, service: str, argv: list[str]) -> None:
    if argv[1] == 'run':
        assert argv[3] in console_scripts()[argv[2]], (where, argv)
        return
    assert (SRC / argv[2] / 'launch' / argv[3]).is_file(), (where, argv)
    plan = _plan(argv)
    declared = {a.name for a in plan.arguments}
    given = {a.split(':=', 1)[0] for a in argv[4:]}
    assert given <= declared, (where, sorted(given - declared))
    assert not plan.undeclared, (where, plan.undeclared)
    assert plan.nodes, where


@pytest.mark.parametrize(('where', 'service', 'argv'), ROS_COMMANDS, ids=_IDS)
def test_container_launches_start_console_scripts_that_the_packages_declare(
        where: str, service: str, argv: list[str]) -> None:
    scripts = console_scripts()
    nodes = [(argv[2], argv[3])] if argv[1] == 'run' else [
        (n.package, n.executable) for n in _plan(argv).nodes]
    for package, executable in nodes:
        assert package in scripts, (where, package)
        assert executable in scripts[package], (where, package, executable)
        assert defines(package, scripts[package][executable]), (where, package, executable)


def _device_targets(service: dict[str, Any]) -> set[str]:
    return {d.split(':')[-1] for d in service.get('devices', [])}


def test_a_serial_port_given_to_a_node_is_a_device_of_its_container() -> None:
    services, checked = compose_services(), 0
    for where, service, argv in ROS_COMMANDS:
        if argv[1] != 'launch':
            continue
        for node in _plan(argv).nodes:
            for param in node.parameters:
                if isinstance(param, ParamValueArg) and param.name == 'port':
                    assert param.value in _device_targets(services[service]), (where, node)
                    checked += 1
    assert checked, 'no containerised node takes a serial port'


def test_containers_run_headless() -> None:
    for where, _, argv in ROS_COMMANDS:
        if argv[1] == 'launch':
            for node in _plan(argv).nodes:
                for param in node.parameters:
                    if isinstance(param, ParamValueArg) and param.name == 'gui':
                        assert str(param.value).lower() in ('false', '0'), (where, node.name)


def test_compose_builds_the_dockerfile_from_a_context_that_holds_what_it_copies() -> None:
    _, stages = dockerfile()
    sources = [w for s in stages for ins in s.instructions if ins.keyword == 'COPY'
               and '--from=' not in ins.args for w in ins.args.split()[:-1]
               if not w.startswith('--')]
    assert sources
    rules = [r for r in (DOCKER / 'Dockerfile.dockerignore').read_text().splitlines()
             if r and not r.startswith('#')]
    assert rules[0] == '**', 'the filter is expected to start by excluding everything'
    allowed = {r[1:].rstrip('/') for r in rules if r.startswith('!')}
    for name, service in compose_services().items():
        context = (DOCKER / service['build']['context']).resolve()
        assert (context / service['build']['dockerfile']).resolve() == DOCKER / 'Dockerfile'
        for source in sources:
            assert list(context.glob(source)), (name, source)
            assert any(source == a or source.startswith(a + '/') for a in allowed), source


