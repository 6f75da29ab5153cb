"""Name validation and resolution, checked against the tables of rcl's and rmw's own tests."""

import re

from hypothesis import given
from hypothesis import strategies as st
import pytest

from worm_dds.errors import NameValidationError
from worm_dds.names import (
    dds_service_topic_names,
    dds_topic_name,
    expand_topic_name,
    fully_qualified_node_name,
    NAMESPACE_MAX_LENGTH,
    NODE_NAME_MAX_LENGTH,
    Remap,
    RemapKind,
    resolve_node_identity,
    resolve_service_name,
    resolve_topic_name,
    TOPIC_MAX_NAME_LENGTH,
    validate_full_topic_name,
    validate_namespace,
    validate_node_name,
    validate_topic_name,
)
from worm_dds.rosargs import parse_ros_args


def remaps(*rules: str) -> tuple[Remap, ...]:
    args: list[str] = ['--ros-args']
    for rule in rules:
        args += ['-r', rule]
    return parse_ros_args(args)[0].remaps


# rcl/test/rcl/test_validate_topic_name.cpp, various_valid_topics
@pytest.mark.parametrize('name', [
    'foo', 'abc123', '_foo', 'Foo', 'BAR', '~', 'foo/bar', '~/foo', '{foo}_bar',
    'foo/{ping}/bar', 'foo/_bar', 'foo_/bar', 'foo_', '/foo', '/bar/baz', '/_private/thing',
    '/public_namespace/_private/thing', '{foo1}', '{foo_bar}', '{_bar}'])
def test_validate_topic_name_accepts_rcl_valid_topics(name: str) -> None:
    validate_topic_name(name)


# rcl/test/rcl/test_validate_topic_name.cpp, various_invalid_topics
@pytest.mark.parametrize(('name', 'reason', 'index'), [
    ('123abc', 'token must not start with a number', 0),
    ('123', 'token must not start with a number', 0),
    (' ', "other than alphanumerics, '_', '~', '{', or '}'", 0),
    ('foo bar', "other than alphanumerics, '_', '~', '{', or '}'", 3),
    ('/~', "tilde '~' unless it is the first character", 1),
    ('~foo', "tilde '~' that is not followed by a forward slash", 1),
    ('foo~', "tilde '~' unless it is the first character", 3),
    ('foo~/bar', "tilde '~' unless it is the first character", 3),
    ('foo/~bar', "tilde '~' unless it is the first character", 4),
    ('foo/~/bar', "tilde '~' unless it is the first character", 4),
    ('foo/', 'must not end with a forward slash', 3),
    ('', 'must not be empty string', 0),
    ('foo/123bar', 'token must not start with a number', 4),
    ('foo/bar}/baz', 'unmatched (unbalanced) curly braces', 7),
    ('foo/{bar', 'unmatched (unbalanced) curly braces', 4),
    ('{$}', 'substitution name must not contain characters', 1),
    ('{{bar}_baz}', 'substitution name must not contain characters', 1),
    ('foo/{bar/baz}', 'substitution name must not contain characters', 8),
    ('{1foo}', 'substitution name must not start with a number', 1),
])
def test_validate_topic_name_rejects_rcl_invalid_topics(name: str, reason: str,
                                                        index: int) -> None:
    with pytest.raises(NameValidationError, match=re.escape(reason)) as info:
        validate_topic_name(name)
    assert f'(at index {index})' in str(info.value)


# rmw/test/test_validate_full_topic_name.cpp
@pytest.mark.parametrize(('name', 'reason', 'index'), [
    ('', 'topic name must not be empty', 0),
    ('not_absolute', "topic name must be absolute, it must lead with a '/'", 0),
    ('not/absolute', "topic name must be absolute, it must lead with a '/'", 0),
    ('/ends/with/', "topic name must not end with a '/'", 10),
    ('/', "topic name must not end with a '/'", 0),
    ('/~/unexpanded_tilde', "other than alphanumerics, '_', or '/'", 1),
    ('/unexpanded_sub/{node}', "other than alphanumerics, '_', or '/'", 16),
    ('/question?', "other than alphanumerics, '_', or '/'", 9),
    ('/with spaces', "other than alphanumerics, '_', or '/'", 5),
    ('/repeated//slashes', "topic name must not contain repeated '/'", 10),
    ('/9starts_with_number', 'must not have a token that starts with a number', 1),
    ('/starts/42with/number', 'must not have a token that starts with a number', 8),
    ('/' + 'a' * TOPIC_MAX_NAME_LENGTH, "topic length should not exceed '247'",
     TOPIC_MAX_NAME_LENGTH - 1),
])
def test_validate_full_topic_name_rejects_rmw_cases(name: str, reason: str, index: int) -> None:
    with pytest.raises(NameValidationError, match=re.escape(reason)) as info:
        validate_full_topic_name(name)
    assert f'(at index {index})' in str(info.value)


def test_validation_error_shows_a_caret_under_the_bad_character() -> None:
    with pytest.raises(NameValidationError) as info:
        validate_full_topic_name('/foo//bar')
    lines = str(info.value).splitlines()
    assert lines[1] == "  '/foo//bar'"
    assert lines[2].index('^') == lines[1].index("'") + 1 + 5


def test_validate_full_topic_name_accepts_nested_names() -> None:
    validate_full_topic_name('/with_one/namespace')
    validate_full_topic_name('/' + 'a' * (TOPIC_MAX_NAME_LENGTH - 1))


@pytest.mark.parametrize(('name', 'reason'), [
    ('', 'node name must not be empty'),
    ('my node', "node name must not contain characters other than alphanumerics or '_'"),
    ('/invalid_node', "node name must not contain characters other than alphanumerics or '_'"),
    ('1node', 'node name must not start with a number'),
    ('n' * (NODE_NAME_MAX_LENGTH + 1), "node name length should not exceed '255'"),
])
def test_validate_node_name_rejects_with_rmw_message(name: str, reason: str) -> None:
    with pytest.raises(NameValidationError, match=re.escape(reason)):
        validate_node_name(name)


@pytest.mark.parametrize(('namespace', 'reason'), [
    ('', 'namespace must not be empty'),
    ('ns', "namespace must be absolute, it must lead with a '/'"),
    ('/ns/', "namespace must not end with a '/', unless only a '/'"),
    ('/white space', 'namespace must not contain characters other than alphanumerics'),
    ('/a//b', "namespace must not contain repeated '/'"),
    ('/a/7b', 'namespace must not have a token that starts with a number'),
    ('/' + 'n' * NAMESPACE_MAX_LENGTH, "namespace should not exceed '245'"),
])
def test_validate_namespace_rejects_with_rmw_message(namespace: str, reason: str) -> None:
    with pytest.raises(NameValidationError, match=re.escape(reason)):
        validate_namespace(namespace)


def test_validate_namespace_accepts_root_and_nested() -> None:
    validate_namespace('/')
    validate_namespace('/worm/sim')


# rcl/test/rcl/test_expand_topic_name.cpp, various_valid_topics
@pytest.mark.parametrize(('topic', 'node', 'ns', 'expected'), [
    ('/chatter', 'my_node', '/my_ns', '/chatter'),
    ('chatter', 'my_node', '/my_ns', '/my_ns/chatter'),
    ('{node}/chatter', 'my_node', '/my_ns', '/my_ns/my_node/chatter'),
    ('/{node}', 'my_node', '/my_ns', '/my_node'),
    ('{node}', 'my_node', '/my_ns', '/my_ns/my_node'),
    ('{ns}', 'my_node', '/my_ns', '/my_ns'),
    ('{namespace}', 'my_node', '/my_ns', '/my_ns'),
    ('{namespace}/{node}/chatter', 'my_node', '/my_ns', '/my_ns/my_node/chatter'),
    ('/foo/{namespace}', 'my_node', '/my_ns', '/foo//my_ns'),
    ('ping', 'my_node', '/', '/ping'),
    ('ping', 'my_node', '/my_ns', '/my_ns/ping'),
    ('/ping', 'my_node', '/', '/ping'),
    ('/ping', 'my_node', '/my_ns', '/ping'),
    ('~', 'my_node', '/', '/my_node'),
    ('~', 'my_node', '/my_ns', '/my_ns/my_node'),
    ('~/ping', 'my_node', '/', '/my_node/ping'),
    ('~/ping', 'my_node', '/my_ns', '/my_ns/my_node/ping'),
])
def test_expand_topic_name_matches_rcl_table(topic: str, node: str, ns: str,
                                             expected: str) -> None:
    assert expand_topic_name(topic, node, ns) == expected


def test_expand_topic_name_uses_custom_substitutions() -> None:
    assert expand_topic_name('{ping}', 'my_node', '/my_ns', {'ping': 'pong'}) == '/my_ns/pong'


@pytest.mark.parametrize(('topic', 'node', 'ns', 'message'), [
    ('white space', 'my_node', '/my_ns', 'topic name must not contain characters'),
    ('{node}/chatter', '/invalid_node', '/my_ns', 'node name must not contain characters'),
    ('{node}/chatter', 'my_node', 'white space', 'namespace must be absolute'),
    ('{doesnotexist}', 'my_node', '/my_ns', r'unknown substitution: \{doesnotexist\}'),
])
def test_expand_topic_name_refuses_invalid_input(topic: str, node: str, ns: str,
                                                 message: str) -> None:
    with pytest.raises(NameValidationError, match=message):
        expand_topic_name(topic, node, ns)


# rcl/test/rcl/test_remap.cpp
@pytest.mark.parametrize(('rules', 'topic', 'node', 'ns', 'expected'), [
    (('/bar/foo:=/foo/bar',), '/bar/foo', 'NodeName', '/', '/foo/bar'),
    (('/bar/foo:=/foo/bar',), '/foo/bar', 'NodeName', '/', '/foo/bar'),
    (('foo:=bar',), '/ns/foo', 'NodeName', '/ns', '/ns/bar'),
    (('Node1:/foo:=/foo/bar', 'Node2:/foo:=/this_one', 'Node3:/foo:=/bar/foo'),
     '/foo', 'Node1', '/', '/foo/bar'),
    (('Node1:/foo:=/foo/bar', 'Node2:/foo:=/this_one', 'Node3:/foo:=/bar/foo'),
     '/foo', 'Node2', '/', '/this_one'),
    (('Node1:/foo:=/foo/bar', 'Node2:/foo:=/this_one', 'Node3:/foo:=/bar/foo'),
     '/foo', 'Node3', '/', '/bar/foo'),
    (('Node1:/foo:=/foo/bar',), '/foo', 'Other', '/', '/foo'),
    (('__ns:=/namespace', '__node:=remap_name', '/foobar:=/foo/bar'),
     '/foobar', 'NodeName', '/', '/foo/bar'),
    (('rostopic://foo:=bar',), '/ns/foo', 'NodeName', '/ns', '/ns/bar'),
    (('rosservice://foo:=bar',), '/ns/foo', 'NodeName', '/ns', '/ns/foo'),
    (('chatter:=first', 'chatter:=second'), 'chatter', 'n', '/', '/first'),
    (('~/out:=~/in',), '~/out', 'n', '/w', '/w/n/in'),
])
def test_resolve_topic_name_matches_rcl_remap_table(rules: tuple[str, ...], topic: str,
                                                    node: str, ns: str,
                                                    expected: str) -> None:
    assert resolve_topic_name(topic, node, ns, remaps(*rules)) == expected


def test_resolve_service_name_uses_service_rules_only() -> None:
    rules = remaps('rosservice://foo:=bar', 'rostopic://baz:=qux')
    assert resolve_service_name('/ns/foo', 'NodeName', '/ns', rules) == '/ns/bar'
    assert resolve_service_name('/ns/baz', 'NodeName', '/ns', rules) == '/ns/baz'


def test_resolve_topic_name_refuses_an_invalid_expansion() -> None:
    with pytest.raises(NameValidationError, match="must not contain repeated '/'"):
        resolve_topic_name('/foo/{namespace}', 'my_node', '/my_ns')


@pytest.mark.parametrize(('rules', 'node', 'expected'), [
    (('__ns:=/foo/bar',), 'NodeName', ('NodeName', '/foo/bar')),
    (('Node1:__ns:=/foo/bar', 'Node2:__ns:=/this_one'), 'Node2', ('Node2', '/this_one')),
    (('__node:=firstname', '__node:=secondname'), 'NodeName', ('firstname', '/')),
    (('/foobar:=/foo', '__ns:=/namespace', '__node:=remap_name'), 'NodeName',
     ('remap_name', '/namespace')),
    (('__name:=other',), 'NodeName', ('other', '/')),
])
def test_resolve_node_identity_applies_first_matching_rules(
        rules: tuple[str, ...], node: str, expected: tuple[str, str]) -> None:
    assert resolve_node_identity(node, '', remaps(*rules)) == expected


def test_resolve_node_identity_makes_namespace_absolute_and_validates() -> None:
    assert resolve_node_identity('planner', 'worm') == ('planner', '/worm')
    with pytest.raises(NameValidationError, match='node name must not start with a number'):
        resolve_node_identity('x', '/', (Remap(None, '__node', '9x', RemapKind.NODENAME),))
    with pytest.raises(NameValidationError, match="namespace must not end with a '/'"):
        resolve_node_identity('x', '/', remaps('__ns:=/a/'))


def test_fully_qualified_node_name_joins_with_one_slash() -> None:
    assert fully_qualified_node_name('/', 'talker') == '/talker'
    assert fully_qualified_node_name('/worm', 'planner') == '/worm/planner'
    assert fully_qualified_node_name('', 'planner') == '/planner'


def test_dds_names_carry_ros_prefixes() -> None:
    assert dds_topic_name('/worm/joint_states') == 'rt/worm/joint_states'
    assert dds_service_topic_names('/add') == ('rq/addRequest', 'rr/addReply')


_token = st.from_regex(r'[a-z_][a-z0-9_]{0,8}', fullmatch=True)


@given(st.lists(_token, min_size=1, max_size=4), _token, st.lists(_token, max_size=3))
def test_expanded_relative_names_are_valid_full_names(parts: list[str], node: str,
                                                      ns_parts: list[str]) -> None:
    namespace = '/' + '/'.join(ns_parts) if ns_parts else '/'
    expanded = expand_topic_name('/'.join(parts), node, namespace)
    validate_full_topic_name(expanded)
    assert expanded.endswith('/'.join(parts))
    assert expanded.startswith(namespace)


def test_remap_kind_flags_combine() -> None:
    assert Remap(None, 'a', 'b').kind == RemapKind.TOPIC | RemapKind.SERVICE
