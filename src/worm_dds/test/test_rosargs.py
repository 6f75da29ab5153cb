"""--ros-args parsing, following rcl's test_arguments.cpp and rclpy's behaviour."""

import logging
import re

import pytest

from worm_dds.errors import ArgumentError
from worm_dds.rosargs import (
    ParamFile,
    ParamOverride,
    parse_param_rule,
    parse_remap_rule,
    parse_ros_args,
    Remap,
    RemapKind,
    remove_ros_args,
    RosArgs,
)


def test_arguments_outside_ros_args_are_returned_untouched() -> None:
    args, rest = parse_ros_args(['prog', '--flag', 'value'])
    assert args == RosArgs()
    assert rest == ['prog', '--flag', 'value']


def test_ros_args_block_ends_at_double_dash_and_may_repeat() -> None:
    argv = ['prog', 'a', '--ros-args', '-r', 'x:=y', '--', 'b', '--ros-args', '-p', 'p:=1', 'c']
    with pytest.raises(ArgumentError, match=r"Found unknown ROS arguments: \['c'\]"):
        parse_ros_args(argv)
    args, rest = parse_ros_args(argv[:-1])
    assert rest == ['prog', 'a', 'b']
    assert args.remaps == (Remap(None, 'x', 'y'),)
    assert args.parameters == (ParamOverride(None, 'p', 1),)


def test_ros_args_run_to_the_end_without_double_dash() -> None:
    args, rest = parse_ros_args(['prog', '--ros-args', '--params-file', 'f.yaml', '-e', '/enc'])
    assert rest == ['prog']
    assert args.param_files == ('f.yaml',)
    assert args.enclave == '/enc'


@pytest.mark.parametrize(('rule', 'value'), [
    ('a:=1', 1), ('a:=-7', -7), ('a:=0x1f', 31), ('a:=010', 8),
    ('a:=1.0', 1.0), ('a:=1e3', 1000.0), ('a:=.5', 0.5),
    ('a:=true', True), ('a:=False', False), ('a:=yes', True), ('a:=off', False),
    ('a:=hello', 'hello'), ("a:='1'", '1'), ('a:="true"', 'true'), ('a:=null', 'null'),
    ('a:=[1, 2]', [1, 2]), ('a:=[1.5, 2.5]', [1.5, 2.5]), ('a:=[a, b]', ['a', 'b']),
    ('a:=[true, false]', [True, False]), ('a:=hello world', 'hello world'),
])
def test_param_values_are_typed_like_rcl(rule: str, value: object) -> None:
    parsed = parse_param_rule(rule)
    assert parsed.value == value
    assert type(parsed.value) is type(value)


def test_param_rule_takes_node_prefix_and_dotted_names() -> None:
    assert parse_param_rule('planner:gait.eta:=0.01') == ParamOverride('planner', 'gait.eta', 0.01)
    assert parse_param_rule('use_sim_time:=true') == ParamOverride(None, 'use_sim_time', True)


@pytest.mark.parametrize(('rule', 'message'), [
    ('a:=[1, 2.0]', "Value type 'double' do not belong"),
    ('a:={b: 1}', 'a mapping is not a parameter value'),
    ('a:=', 'no parameter value'),
    ('a', "expected '.' or ':='"),
    ('*:=1', "Wildcard '\\*' is not implemented"),
    ('a:=[]', 'empty sequence'),
])
def test_malformed_param_rules_raise_naming_the_rule(rule: str, message: str) -> None:
    with pytest.raises(ArgumentError, match="Couldn't parse parameter override rule: '-p "):
        parse_ros_args(['--ros-args', '-p', rule])
    with pytest.raises(ArgumentError, match=message):
        parse_param_rule(rule)


@pytest.mark.parametrize(('rule', 'expected'), [
    ('foo:=bar', Remap(None, 'foo', 'bar')),
    ('/foo/bar:=~/baz', Remap(None, '/foo/bar', '~/baz')),
    ('talker:chatter:=/out', Remap('talker', 'chatter', '/out')),
    ('__node:=renamed', Remap(None, '__node', 'renamed', RemapKind.NODENAME)),
    ('__name:=renamed', Remap(None, '__node', 'renamed', RemapKind.NODENAME)),
    ('talker:__node:=renamed', Remap('talker', '__node', 'renamed', RemapKind.NODENAME)),
    ('__ns:=/worm/sim', Remap(None, '__ns', '/worm/sim', RemapKind.NAMESPACE)),
    ('rostopic://foo:=bar', Remap(None, 'foo', 'bar', RemapKind.TOPIC)),
    ('rosservice://foo:=bar', Remap(None, 'foo', 'bar', RemapKind.SERVICE)),
])
def test_remap_rules_parse_like_rcl(rule: str, expected: Remap) -> None:
    assert parse_remap_rule(rule) == expected


@pytest.mark.parametrize(('rule', 'message'), [
    ('foo', "expected '/' or ':='"),
    ('foo:=', 'expected a name token'),
    ('__ns:=relative', 'a fully qualified namespace'),
    ('__node:=9bad', 'expected a valid node name'),
    ('foo:=\\1', 'Backreferences are not implemented'),
    ('/foo/**:=x', "Wildcard '\\*\\*' is not implemented"),
    ('foo bar:=x', "expected '/' or ':='"),
    ('a__b:=c', "expected '/' or ':='"),
])
def test_malformed_remap_rules_raise(rule: str, message: str) -> None:
    with pytest.raises(ArgumentError, match=message):
        parse_remap_rule(rule)
    expected = re.escape(f"Couldn't parse remap rule: '--remap {rule}'")
    with pytest.raises(ArgumentError, match=expected):
        parse_ros_args(['--ros-args', '--remap', rule])


@pytest.mark.parametrize(('flag', 'message'), [
    ('-p', "Couldn't parse trailing -p flag. No parameter override rule found."),
    ('-r', "Couldn't parse trailing -r flag. No remap rule found."),
    ('--params-file', "Couldn't parse trailing --params-file flag. No file path provided."),
    ('--log-level', "Couldn't parse trailing --log-level flag. No log level provided."),
    ('-e', "Couldn't parse trailing -e flag. No enclave path provided."),
])
def test_trailing_flags_without_value_raise_rcl_message(flag: str, message: str) -> None:
    with pytest.raises(ArgumentError, match=message):
        parse_ros_args(['prog', '--ros-args', flag])


def test_unknown_ros_arguments_are_listed() -> None:
    with pytest.raises(ArgumentError, match=r"\['--bogus', 'stray'\]"):
        parse_ros_args(['--ros-args', '--bogus', '-r', 'a:=b', 'stray'])


def test_log_levels_default_and_named() -> None:
    args, _ = parse_ros_args(['--ros-args', '--log-level', 'DEBUG', '--log-level',
                              'worm.planner:=Warning', '--log-level', 'error'])
    assert args.log_levels == ((None, 'debug'), ('worm.planner', 'warn'), (None, 'error'))
    assert args.log_level == 'error'


@pytest.mark.parametrize(('value', 'message'), [
    ('loud', 'valid severity level'), (':=info', 'name is empty'), ('a:=loud', 'severity')])
def test_bad_log_levels_raise(value: str, message: str) -> None:
    with pytest.raises(ArgumentError, match=message):
        parse_ros_args(['--ros-args', '--log-level', value])


def test_logging_flags_are_accepted() -> None:
    args, _ = parse_ros_args(['--ros-args', '--disable-stdout-logs', '--enable-rosout-logs',
                              '--disable-external-lib-logs', '--log-file-name', 'x',
                              '--log-config-file', 'c.conf'])
    assert (args.stdout_logs, args.rosout_logs, args.external_lib_logs) == (False, True, False)
    assert (args.log_file_name, args.log_config_file) == ('x', 'c.conf')


def test_node_name_and_namespace_come_from_global_rules() -> None:
    args, _ = parse_ros_args(['--ros-args', '-r', 'other:__node:=no', '-r', '__node:=yes',
                              '-r', '__ns:=/worm'])
    assert (args.node_name, args.namespace) == ('yes', '/worm')


def test_param_sources_keep_command_line_order() -> None:
    args, _ = parse_ros_args(['--ros-args', '-p', 'a:=1', '--params-file', 'f', '-p', 'b:=x'])
    assert args.param_sources == (ParamOverride(None, 'a', 1), ParamFile('f'),
                                  ParamOverride(None, 'b', 'x'))


def test_deprecated_bare_remap_outside_ros_args_is_a_rule_with_a_warning(
        caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING):
        args, rest = parse_ros_args(['prog', 'chatter:=talk', 'plain'])
    assert args.remaps == (Remap(None, 'chatter', 'talk'),)
    assert rest == ['prog', 'plain']
    assert 'deprecated' in caplog.text


def test_remove_ros_args_keeps_program_and_user_args() -> None:
    argv = ['prog', '--user', '--ros-args', '-p', 'a:=1', '-r', '__ns:=/w', '--', 'tail']
    assert remove_ros_args(argv) == ['prog', '--user', 'tail']


def test_ros_args_flag_inside_a_block_is_ignored() -> None:
    args, rest = parse_ros_args(['--ros-args', '--ros-args', '-p', 'a:=2'])
    assert rest == []
    assert args.parameters[0].value == 2
