"""Node-name arguments of ``worm param``, checked as node names (``worm_cli.node_names``)."""

from __future__ import annotations

import pytest

from worm_cli.cli import main
from worm_cli.node_names import absolute_node_name, graph_node_names, NodeNameError


@pytest.mark.parametrize(('text', 'full'), [
    ('/worm/twin', '/worm/twin'),
    ('/twin', '/twin'),
    ('twin', '/twin'),
    ('worm/twin', '/worm/twin'),
    ('_hidden', '/_hidden'),
])
def test_a_node_name_is_fully_qualified_or_relative_to_the_root(text: str, full: str) -> None:
    assert absolute_node_name(text) == full


def test_a_relative_node_name_is_resolved_against_the_namespace() -> None:
    assert absolute_node_name('twin', '/worm') == '/worm/twin'
    assert absolute_node_name('/twin', '/worm') == '/twin'


@pytest.mark.parametrize(('text', 'why'), [
    ('2twin', 'node name must not start with a number'),
    ('worm/2twin', 'node name must not start with a number'),
    ('twin-1', "node name must not contain characters other than alphanumerics or '_'"),
    ('worm/', 'node name must not be empty'),
    ('/', 'node name must not be empty'),
    ('', 'node name must not be empty'),
    ('/worm//twin', "namespace must not end with a '/'"),
    ('/2worm/twin', 'namespace must not have a token that starts with a number'),
])
def test_a_bad_node_name_is_refused_as_a_node_name(text: str, why: str) -> None:
    with pytest.raises(NodeNameError) as caught:
        absolute_node_name(text)
    message = str(caught.value)
    assert f'{text!r} is not a valid node name' in message and why in message
    assert 'topic' not in message
    assert caught.value.exit_code == 2


def test_worm_param_says_node_name_for_a_bad_node(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['param', 'get', 'twin.x', 'rate']) == 2
    err = capsys.readouterr().err
    assert "worm param: error: 'twin.x' is not a valid node name" in err
    assert 'topic' not in err


class _Graph:
    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return [('twin', '/worm'), ('listener', '/'), ('_worm_param_1', '/'),
                ('controller', '/worm'), ('twin', '/worm')]


def test_graph_node_names_are_fully_qualified_without_hidden_ones() -> None:
    assert graph_node_names(_Graph()) == ['/listener', '/worm/controller', '/worm/twin']
    assert graph_node_names(_Graph(), exclude=['/listener']) == [
        '/worm/controller', '/worm/twin']
