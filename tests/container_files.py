"""
Readers for the container and CI files and what they refer to (tests/test_docker_*.py).

A Dockerfile parser, the compose services and the workflow, the literal arguments of the
packages' setup.py files (console scripts, requirements), the dependency keys of their
package.xml, and the shell commands of Markdown code blocks and scripts. Static: no Docker
engine, no network.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path
import re
import shlex
from typing import Any

from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
import yaml


ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / 'src'
DOCKER = ROOT / 'docker'
LAUNCH = SRC / 'worm_bringup' / 'launch'
WORKFLOWS = ROOT / '.github' / 'workflows'
COMPOSE_FILE = 'docker/compose.yaml'
#: Variables a base image sets (the official ros images: ENV ROS_DISTRO, LANG, LC_ALL) and every
#: image or runner has.
IMAGE_ENV = {'ros': {'ROS_DISTRO', 'LANG', 'LC_ALL'}}
ALWAYS_SET = {'HOME', 'PATH', 'PWD', 'USER', 'SHELL'}
_VAR = re.compile(r'\$(?:\{([A-Za-z_]\w*)(?:[:?+-][^}]*)?\}|([A-Za-z_]\w*))')
ASSIGNED = re.compile(r'(?:^|[\s;&|(])(?:export\s+)?([A-Za-z_]\w*)=')
IMAGE_REF = re.compile(r'[a-z0-9]+(?:[._/-][a-z0-9]+)*(?::\w[\w.-]{0,127})?'
                        r'(?:@sha256:[0-9a-f]{64})?')


# --- Dockerfile -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Instruction:
    """One Dockerfile instruction, continuation lines joined and comment lines dropped."""

    keyword: str
    args: str
    line: int


@dataclass
class Stage:
    """A build stage: its FROM (as written), its name and its instructions."""

    base: str
    name: str | None
    instructions: list[Instruction] = field(default_factory=list)


def parse_dockerfile(text: str) -> tuple[list[Instruction], list[Stage]]:
    """The global instructions (before the first FROM) and the stages of ``text``."""
    instructions: list[Instruction] = []
    pending, start = '', 0
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith('#'):
            continue   # comments and blank lines, also inside a continued instruction
        if not pending:
            start = number
        if stripped.endswith('\\'):
            pending += stripped[:-1] + ' '
            continue
        keyword, _, args = (pending + stripped).partition(' ')
        instructions.append(Instruction(keyword.upper(), args.strip(), start))
        pending = ''
    assert not pending, 'the Dockerfile ends inside a continued instruction'
    preamble: list[Instruction] = []
    stages: list[Stage] = []
    for ins in instructions:
        if ins.keyword == 'FROM':
            words = [w for w in ins.args.split() if not w.startswith('--')]
            name = words[2] if len(words) == 3 and words[1].upper() == 'AS' else None
            stages.append(Stage(words[0], name))
        elif stages:
            stages[-1].instructions.append(ins)
        else:
            preamble.append(ins)
    return preamble, stages


def dockerfile() -> tuple[list[Instruction], list[Stage]]:
    """docker/Dockerfile parsed."""
    return parse_dockerfile((DOCKER / 'Dockerfile').read_text(encoding='utf-8'))


def arg_defaults(instructions: list[Instruction]) -> dict[str, str | None]:
    """ARG name → its default (None without one), the last declaration winning."""
    out: dict[str, str | None] = {}
    for ins in instructions:
        if ins.keyword == 'ARG':
            name, eq, default = ins.args.partition('=')
            out[name.strip()] = default.strip().strip('"') if eq else None
    return out


def unquoted_shell(script: str) -> str:
    """``script`` without its single-quoted parts (the shell does not expand them)."""
    return re.sub(r"'[^']*'", "''", script)


def variables_used(text: str) -> set[str]:
    """Names of the $NAME and ${NAME…} references in ``text``."""
    return {a or b for a, b in _VAR.findall(text)}


def substitute(text: str, values: dict[str, str | None]) -> str:
    """``text`` with its variable references replaced by ``values`` (each must have one)."""
    def one(m: re.Match[str]) -> str:
        value = values.get(m.group(1) or m.group(2))
        assert value is not None, f'{m.group(0)} has no default'
        return value
    return _VAR.sub(one, text)


def resolved_bases(preamble: list[Instruction], stages: list[Stage]) -> list[str]:
    """Each stage's base image with the global ARG defaults, or ``stage:<name>``."""
    defaults = arg_defaults(preamble)
    names: set[str] = set()
    out = []
    for stage in stages:
        base = substitute(stage.base, defaults)
        out.append(f'stage:{base}' if base in names else base)
        if stage.name:
            names.add(stage.name)
    return out


# --- compose, workflow, setup files, READMEs and commands -------------------------------------

def compose_services() -> dict[str, Any]:
    """The services of docker/compose.yaml."""
    services: dict[str, Any] = yaml.safe_load(
        (DOCKER / 'compose.yaml').read_text(encoding='utf-8'))['services']
    return services


def github_workflow() -> dict[Any, Any]:
    """The repository's GitHub workflow (there is one)."""
    files = sorted(WORKFLOWS.glob('*.y*ml'))
    assert len(files) == 1, files
    loaded: dict[Any, Any] = yaml.safe_load(files[0].read_text(encoding='utf-8'))
    return loaded


def _setup_kwargs(setup: Path) -> dict[str, Any]:
    """The literal keyword arguments of the setup() call in ``setup``."""
    for node in ast.walk(ast.parse(setup.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup':
            out = {}
            for kw in node.keywords:
                try:
                    out[kw.arg] = ast.literal_eval(kw.value)
                except ValueError:
                    pass   # computed (package_name, glob calls)
            return out
    raise AssertionError(f'{setup} has no setup() call')


def console_scripts() -> dict[str, dict[str, str]]:
    """Per package folder: console script name → 'module:function'."""
    out = {}
    for setup in sorted(SRC.glob('*/setup.py')):
        lines = _setup_kwargs(setup).get('entry_points', {}).get('console_scripts', [])
        out[setup.parent.name] = {n.strip(): t.strip() for n, _, t in
                                  (line.partition('=') for line in lines)}
    return out


def defines(package: str, target: str) -> bool:
    """Whether the module of entry point ``target`` in src/``package`` defines its function."""
    module, _, name = target.partition(':')
    base = SRC / package / Path(*module.split('.'))
    path = base.with_suffix('.py') if base.with_suffix('.py').is_file() else base / '__init__.py'
    if not path.is_file():
        return False
    for node in ast.parse(path.read_text(encoding='utf-8')).body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name == name:
            return True
        if isinstance(node, ast.ImportFrom) and any((a.asname or a.name) == name
                                                    for a in node.names):
            return True
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name
                                                for t in node.targets):
            return True     # ``twin = guarded('worm_sim.twin_node:main')``
    return False


def requirements() -> dict[str, SpecifierSet]:
    """Distribution → the versions that all setup.py install_requires together allow."""
    out: dict[str, SpecifierSet] = {}
    for setup in SRC.glob('*/setup.py'):
        for line in _setup_kwargs(setup).get('install_requires', []):
            req = Requirement(line)
            if req.specifier:   # several packages may ask: pip takes all their ranges
                out[req.name] = out.get(req.name, SpecifierSet()) & req.specifier
    return out


def manifest_keys() -> set[str]:
    """Every dependency key that a package.xml names."""
    return {k for p in SRC.glob('*/package.xml')
            for k in re.findall(r'<(?:\w+_)?depend>([^<]+)</', p.read_text(encoding='utf-8'))}


def code_blocks(markdown: str, heading: str | None = None) -> list[str]:
    """The ```bash blocks of ``markdown``; with ``heading``, those of that section only."""
    blocks: list[str] = []
    lang: str | None = None        # the language of the open fence, None outside fences
    body: list[str] = []
    inside = heading is None
    for line in markdown.splitlines():
        if lang is None and line.startswith('```'):
            lang, body = line[3:].strip(), []
        elif lang is not None and line.startswith('```'):
            if inside and lang in ('bash', 'sh'):
                blocks.append(''.join(body))
            lang = None
        elif lang is not None:
            body.append(line + '\n')
        elif heading is not None and re.match(r'#{1,6} ', line):
            inside = line.lstrip('#').strip().startswith(heading)
    return blocks


_SEPARATORS = {';', '&&', '||', '|', '&', 'then', 'do', 'else', '(', ')'}


def _words(code: str) -> list[str]:
    lex = shlex.shlex(code, posix=True, punctuation_chars=True)
    lex.whitespace_split = True
    lex.commenters = '#'
    return list(lex)


def _strip_env(argv: list[str]) -> list[str]:
    while argv and re.fullmatch(r'[A-Za-z_]\w*=\S*', argv[0]):
        argv = argv[1:]
    return argv


def commands(script: str) -> list[tuple[list[str], str]]:
    """(argv, trailing comment) of each command line of a shell ``script``; env prefixes cut."""
    out = []
    for line in script.replace('\\\n', ' ').splitlines():
        argv = _strip_env(_words(line))
        if argv:
            comment = line.rpartition(' # ')[2] if ' # ' in line else ''
            out.append((argv, comment.strip()))
    return out


def split_commands(script: str) -> list[list[str]]:
    """The simple commands of a shell ``script`` (split at ;, &&, ||, |, then, do …)."""
    out: list[list[str]] = []
    for argv, _ in commands(script):
        words: list[str] = []
        for word in argv + [';']:
            if word in _SEPARATORS:
                if _strip_env(words):
                    out.append(_strip_env(words))
                words = []
            else:
                words.append(word)
    return out


def readme_text() -> str:
    """The repository's README.md."""
    return (ROOT / 'README.md').read_text(encoding='utf-8')


def is_prefix(short: list[str], long: list[str]) -> bool:
    """Whether command ``long`` starts with the words of ``short``."""
    return long[:len(short)] == short


def canonical(name: str) -> str:
    """A distribution name as pip compares it."""
    return re.sub(r'[-_.]+', '-', name).lower()
