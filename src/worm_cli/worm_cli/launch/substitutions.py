"""
Launch substitutions ``$(name arg …)`` as ROS 2's launch frontend grammar reads them.

A template is text with substitutions in it; arguments are separated by single spaces and
may be quoted (``'…'`` or ``"…"``) or hold substitutions themselves; a backslash escapes the
next character (a backslash before ``$(`` makes it literal). Supported: ``var``, ``env``,
``optenv``, ``find-pkg-share``, ``find-pkg-prefix``, ``dirname``, ``filename``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
import re
import shlex
from typing import Union

from worm_cli.errors import LaunchError


__all__ = ['Substitution', 'Template', 'SubstitutionContext', 'parse_template', 'evaluate',
           'split_command_line', 'substitute', 'SUPPORTED']

_IDENTIFIER = re.compile(r'[A-Za-z][A-Za-z0-9_-]*')
SUPPORTED = ('var', 'env', 'optenv', 'find-pkg-share', 'find-pkg-prefix', 'dirname',
             'filename')


@dataclass(frozen=True)
class Substitution:
    """``$(name args…)``; each argument is itself a template."""

    name: str
    args: tuple[Template, ...]


Template = tuple[Union[str, Substitution], ...]


@dataclass
class SubstitutionContext:
    """What substitutions read: launch configurations, environment, package lookup, file."""

    configurations: dict[str, str] = field(default_factory=dict)
    environ: Mapping[str, str] = field(default_factory=dict)
    find_share: Callable[[str], Path] | None = None
    find_prefix: Callable[[str], Path] | None = None
    current_file: Path | None = None


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0

    def fail(self, what: str) -> LaunchError:
        return LaunchError(f'bad substitution syntax in {self.text!r} at index {self.pos}: '
                           f'{what}')

    def template(self, quote: str | None) -> Template:
        return self._scan(quote or '', quote)

    def _scan(self, stops: str, quote: str | None) -> Template:
        """Text and substitutions up to the first unescaped character of ``stops`` (or the end)."""
        parts: list[str | Substitution] = []
        buf: list[str] = []
        while self.pos < len(self.text):
            char = self.text[self.pos]
            if char == '\\' and self.pos + 1 < len(self.text):
                buf.append(self.text[self.pos + 1])
                self.pos += 2
            elif self.text.startswith('$(', self.pos):
                _flush(buf, parts)
                parts.append(self.substitution(quote))
            elif char in stops:
                break
            else:
                buf.append(char)
                self.pos += 1
        _flush(buf, parts)
        return tuple(parts)

    def substitution(self, quote: str | None) -> Substitution:
        self.pos += 2
        match = _IDENTIFIER.match(self.text, self.pos)
        if match is None:
            raise self.fail('expected a substitution name after "$("')
        self.pos = match.end()
        args: list[Template] = []
        while self.text.startswith(' ', self.pos):
            self.pos += 1
            args.append(self.argument(quote))
        if not self.text.startswith(')', self.pos):
            raise self.fail("expected ')' or ' '")
        self.pos += 1
        return Substitution(match.group(), tuple(args))

    def argument(self, quote: str | None) -> Template:
        if quote is None and self.text[self.pos:self.pos + 1] in ("'", '"'):
            closing = self.text[self.pos]
            self.pos += 1
            value = self.template(closing)
            if not self.text.startswith(closing, self.pos):
                raise self.fail(f'unterminated {closing}-quoted argument')
            self.pos += 1
            return value
        parts = self._scan(' ()' + ('\'"' if quote is None else quote), quote)
        if not parts:
            raise self.fail('empty argument')
        return parts


def _flush(buf: list[str], parts: list[str | Substitution]) -> None:
    if buf:
        parts.append(''.join(buf))
        buf.clear()


def parse_template(text: str) -> Template:
    """Parse ``text`` into literal strings and substitutions; raise LaunchError if malformed."""
    parser = _Parser(text)
    result = parser.template(None)
    if parser.pos != len(text):
        raise parser.fail('unexpected character')
    return result


def _arity(sub: Substitution, low: int, high: int) -> None:
    if not low <= len(sub.args) <= high:
        expected = str(low) if low == high else f'{low} to {high}'
        raise LaunchError(f"substitution '{sub.name}' takes {expected} argument(s), "
                          f'got {len(sub.args)}')


def _package_path(sub: Substitution, args: list[str],
                  finder: Callable[[str], Path] | None) -> str:
    _arity(sub, 1, 1)
    if finder is None:
        raise LaunchError(f"substitution '{sub.name}' is not available here")
    return str(finder(args[0]))


def _evaluate_one(sub: Substitution, ctx: SubstitutionContext) -> str:
    args = [evaluate(arg, ctx) for arg in sub.args]
    if sub.name == 'var':
        _arity(sub, 1, 1)
        if args[0] not in ctx.configurations:
            raise LaunchError(f"launch configuration '{args[0]}' does not exist")
        return ctx.configurations[args[0]]
    if sub.name in ('env', 'optenv'):
        _arity(sub, 1, 2)
        if args[0] in ctx.environ:
            return ctx.environ[args[0]]
        if len(args) == 2 or sub.name == 'optenv':
            return args[1] if len(args) == 2 else ''
        raise LaunchError(f"environment variable '{args[0]}' does not exist")
    if sub.name == 'find-pkg-share':
        return _package_path(sub, args, ctx.find_share)
    if sub.name == 'find-pkg-prefix':
        return _package_path(sub, args, ctx.find_prefix)
    if sub.name in ('dirname', 'filename'):
        _arity(sub, 0, 0)
        if ctx.current_file is None:
            raise LaunchError(f"substitution '{sub.name}' needs a launch file")
        return str(ctx.current_file.parent if sub.name == 'dirname' else ctx.current_file)
    raise LaunchError(f"unknown substitution '{sub.name}'; supported: {', '.join(SUPPORTED)}")


def evaluate(template: Template, ctx: SubstitutionContext) -> str:
    """Text of a parsed template in ``ctx``."""
    return ''.join(p if isinstance(p, str) else _evaluate_one(p, ctx) for p in template)


def substitute(text: str, ctx: SubstitutionContext) -> str:
    """Parse and evaluate ``text`` in one step."""
    return evaluate(parse_template(text), ctx)


def split_command_line(text: str, ctx: SubstitutionContext) -> list[str]:
    """
    ``args`` / ``ros_args`` text as launch's ``ExecuteProcess._parse_cmdline`` splits it.

    The literal text is split with shell rules; each substitution's value stays whole and joins
    the text it touches (``--link $(var port)`` is two arguments whatever the port holds).
    """
    args: list[str] = []
    current: list[str] = []

    def flush() -> None:
        if current:
            args.append(''.join(current))
            current.clear()
    for part in parse_template(text):
        if isinstance(part, Substitution):
            current.append(evaluate((part,), ctx))
            continue
        tokens = shlex.split(part)
        if not tokens:
            flush()
            continue
        if part[0].isspace():
            flush()
        current.append(tokens[0])
        for token in tokens[1:]:
            flush()
            current.append(token)
        if part[-1].isspace():
            flush()
    flush()
    return args
