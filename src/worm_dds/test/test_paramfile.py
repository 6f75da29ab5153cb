"""Parameter YAML files: node matching, typing, flattening, precedence and errors."""

import importlib
import inspect
from pathlib import Path
import textwrap
import typing

import pytest

from worm_dds.errors import ParameterError
from worm_dds.paramfile import (
    load_params_file,
    node_name_matches,
    parameter_overrides,
    parse_params_yaml,
)
from worm_dds.rosargs import parse_ros_args


def write(tmp_path: Path, text: str, name: str = 'params.yaml') -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize(('pattern', 'fqn', 'matches'), [
    ('/**', '/planner', True),
    ('/**', '/worm/sim/twin', True),
    ('/worm/planner', '/worm/planner', True),
    ('worm/planner', '/worm/planner', True),
    ('/worm/planner', '/planner', False),
    ('/*', '/planner', True),
    ('/*', '/worm/planner', False),
    ('/*/planner', '/worm/planner', True),
    ('/*/planner', '/a/b/planner', False),
    ('/**/planner', '/a/b/planner', True),
    ('/**/planner', '/planner', True),
    ('/worm/*', '/worm/bus', True),
    ('/worm/**', '/worm/x/y', True),
    ('planner', '/planner', True),
])
def test_node_name_matching_follows_rclpy_wildcards(pattern: str, fqn: str,
                                                    matches: bool) -> None:
    assert node_name_matches(pattern, fqn) is matches


def test_load_selects_matching_entries_with_later_ones_winning(tmp_path: Path) -> None:
    path = write(tmp_path, '''
        /**:
          ros__parameters:
            use_sim_time: true
            rate: 10
        /worm/planner:
          ros__parameters:
            rate: 50
            gait:
              eta: 0.01
              theta: [0.1, 0.2]
        /worm/controller:
          ros__parameters:
            rate: 100
        ''')
    assert load_params_file(path, '/worm/planner') == {
        'use_sim_time': True, 'rate': 50, 'gait.eta': 0.01, 'gait.theta': [0.1, 0.2]}
    assert load_params_file(path, '/other') == {'use_sim_time': True, 'rate': 10}


def test_nested_node_keys_join_into_namespaces(tmp_path: Path) -> None:
    path = write(tmp_path, '''
        worm:
          planner:
            ros__parameters:
              a: 1
          sim:
            twin:
              ros__parameters:
                mode: twin
        ''')
    assert parse_params_yaml(path.read_text()) == {
        'worm/planner': {'a': 1}, 'worm/sim/twin': {'mode': 'twin'}}
    assert load_params_file(path, '/worm/sim/twin') == {'mode': 'twin'}


def test_repeated_entry_keeps_its_first_place(tmp_path: Path) -> None:
    path = write(tmp_path, '''
        /**:
          ros__parameters: {a: 1}
        /n:
          ros__parameters: {a: 2}
        /**:
          ros__parameters: {a: 3}
        ''')
    # rcl merges the second '/**' into the first entry, which the '/n' entry follows.
    assert load_params_file(path, '/n') == {'a': 2}


def test_scalar_typing_matches_rcl(tmp_path: Path) -> None:
    path = write(tmp_path, '''
        /**:
          ros__parameters:
            i: 42
            hex: 0x10
            f: 1e-3
            inf: .inf
            quoted: '5'
            tagged: !!str 7
            y: y
            word: null
            text: hello
        ''')
    params = load_params_file(path, '/x')
    assert params['i'] == 42 and params['hex'] == 16
    assert params['f'] == pytest.approx(1e-3) and params['inf'] == float('inf')
    assert params['quoted'] == '5' and params['tagged'] == '7'
    assert params['y'] is True and params['word'] == 'null' and params['text'] == 'hello'


@pytest.mark.parametrize(('text', 'message'), [
    ('/n:\n  other: 1\n', 'Cannot have a value before ros__parameters at line 2'),
    ('ros__parameters:\n  a: 1\n', 'There are no node names before ros__parameters'),
    ('/n:\n  ros__parameters:\n    a: [1, x]\n', "parameter 'a'.*Value type 'string'"),
    ('/n:\n  ros__parameters:\n    a: &x 1\n    b: *x\n', 'Will not support aliasing'),
    ('/1n:\n  ros__parameters:\n    a: 1\n', "node '/1n'.*must not start with a number"),
    ('/a//n:\n  ros__parameters:\n    a: 1\n', 'contains repeated forward slash'),
    ('/n:\n  ros__parameters:\n    a:\n', "parameter 'a'.*No value at line 3"),
    ('/n: [\n', 'malformed YAML'),
])
def test_malformed_files_raise_naming_file_and_key(tmp_path: Path, text: str,
                                                   message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ParameterError, match=message) as info:
        load_params_file(path, '/n')
    assert str(path) in str(info.value)


def test_missing_file_raises_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match='nope.yaml'):
        load_params_file(tmp_path / 'nope.yaml', '/n')


def test_overrides_combine_files_and_rules_in_command_line_order(tmp_path: Path) -> None:
    first = write(tmp_path, '/**:\n  ros__parameters: {a: 1, b: 1, c: 1}\n', 'first.yaml')
    second = write(tmp_path, '/worm/n:\n  ros__parameters: {b: 2}\n', 'second.yaml')
    args, _ = parse_ros_args(['--ros-args', '--params-file', str(first), '--params-file',
                              str(second), '-p', 'c:=3', '-p', 'n:a:=9', '-p', 'b:=4'])
    # '-p b:=4' lands in the '/**' entry, listed before the '/worm/n' one: the file wins.
    assert parameter_overrides(args.param_sources, '/worm/n') == {'a': 1, 'b': 2, 'c': 3}
    # 'n:a:=9' is an entry of '/n', so it is for the node n in the root namespace only.
    assert parameter_overrides(args.param_sources, '/n') == {'a': 9, 'b': 4, 'c': 3}


def test_rule_after_a_file_overrides_it(tmp_path: Path) -> None:
    path = write(tmp_path, '/**:\n  ros__parameters: {rate: 10}\n')
    args, _ = parse_ros_args(['--ros-args', '--params-file', str(path), '-p', 'rate:=20'])
    assert parameter_overrides(args.param_sources, '/x') == {'rate': 20}
    args, _ = parse_ros_args(['--ros-args', '-p', 'rate:=20', '--params-file', str(path)])
    assert parameter_overrides(args.param_sources, '/x') == {'rate': 10}


def test_overrides_report_unreadable_file(tmp_path: Path) -> None:
    args, _ = parse_ros_args(['--ros-args', '--params-file', str(tmp_path / 'gone.yaml')])
    with pytest.raises(ParameterError, match='gone.yaml'):
        parameter_overrides(args.param_sources, '/x')


def test_rule_overrides_a_node_entry_listed_before_its_first_wildcard_use(tmp_path: Path) -> None:
    path = write(tmp_path, '/worm/planner:\n  ros__parameters: {rate: 10}\n')
    args, _ = parse_ros_args(['--ros-args', '--params-file', str(path), '-p', 'rate:=5'])
    assert parameter_overrides(args.param_sources, '/worm/planner') == {'rate': 5}


@pytest.mark.parametrize('module', ['worm_dds.paramfile', 'worm_dds.rosargs'])
def test_type_hints_of_every_public_function_resolve(module: str) -> None:
    # paramfile once named RosArgs only under TYPE_CHECKING: get_type_hints raised NameError.
    mod = importlib.import_module(module)
    functions = [getattr(mod, name) for name in mod.__all__
                 if inspect.isfunction(getattr(mod, name)) or inspect.isclass(getattr(mod, name))]
    assert functions
    for function in functions:
        typing.get_type_hints(function)


def test_paramfile_does_not_import_rosargs() -> None:
    source = Path(importlib.import_module('worm_dds.paramfile').__file__ or '').read_text()
    assert 'rosargs' not in source
