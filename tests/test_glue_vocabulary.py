"""Every node follows the one glue vocabulary of docs/development.md, "The shape of a node"."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from worm_common.parameters import plain


SRC = Path(__file__).resolve().parent.parent / 'src'

#: (package, node) of every parameterised node.
NODES = [('worm_driver', 'bus'), ('worm_sim', 'twin'), ('worm_gait', 'planner'),
         ('worm_control', 'controller')]


@pytest.mark.parametrize(('package', 'node'), NODES)
def test_the_node_has_the_same_names_in_the_same_files(package: str, node: str) -> None:
    title = node.capitalize()
    params = importlib.import_module(f'{package}.{node}_params')
    assert isinstance(params.PARAMETERS, tuple) and params.PARAMETERS
    assert callable(params.config_from) and callable(params.reconfigure)
    config = getattr(importlib.import_module(f'{package}.config'), f'{title}Config')
    built = params.config_from({s.name: plain(s.default) for s in params.PARAMETERS})
    assert isinstance(built, config)           # the table's defaults build the config
    assert params.reconfigure(built, {}) == built
    for module in (f'{node}_messages', 'health', 'entry_points'):
        assert (SRC / package / package / f'{module}.py').is_file(), module
    source = (SRC / package / package / f'{node}_node.py').read_text(encoding='utf-8')
    tree = ast.parse(source)
    classes = {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert f'{title}Node' in classes and 'main' in functions
    assert 'def _reconfigure(self, changes' in source


def test_no_module_or_class_exists_to_meet_a_line_count() -> None:
    found = []
    for path in sorted(SRC.rglob('*.py')):
        if 'build' in path.relative_to(SRC).parts:   # a setuptools build's copy
            continue
        if path.stem.endswith('_types') or path.stem.endswith('_msgs'):
            found.append(str(path.relative_to(SRC)))
        tree = ast.parse(path.read_text(encoding='utf-8'))
        found += [f'{path.relative_to(SRC)}: {n.name}' for n in ast.walk(tree)
                  if isinstance(n, ast.ClassDef) and n.name.endswith('Mixin')]
    assert not found, found
