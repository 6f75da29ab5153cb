"""
``--ros-args`` command-line parsing, as ``rcl_parse_arguments`` and rclpy do it.

ROS arguments sit between ``--ros-args`` and ``--`` (or the end); there may be several such
blocks. Inside one: ``-p/--param [node:]name:=value``, ``--params-file FILE``,
``-r/--remap [node:]from:=to`` (also ``__node:=``/``__name:=``, ``__ns:=``, ``rostopic://`` and
``rosservice://``), ``--log-level [logger:=]LEVEL``, ``-e/--enclave``, ``--log-file-name``,
``--log-config-file`` and ``--enable-/--disable-{stdout,rosout,external-lib}-logs``. Outside,
a bare ``from:=to`` is still a remap rule, in its deprecated form (rcl warns). Anything else
inside a block is an unknown ROS argument and, as in rclpy's init, an error.

Rules are read with rcl's lexer: a token is ``(([a-zA-Z](_)?)|_)([0-9a-zA-Z](_)?)*``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
import logging
import re

from worm_dds.errors import ArgumentError, ParameterError
from worm_dds.names import Remap, RemapKind
from worm_dds.paramfile import ParamFile, ParamOverride, parse_yaml_value


__all__ = ['RosArgs', 'Remap', 'RemapKind', 'ParamOverride', 'ParamFile', 'LOG_SEVERITIES',
           'parse_ros_args', 'remove_ros_args', 'parse_remap_rule', 'parse_param_rule']

_logger = logging.getLogger(__name__)

ROS_ARGS_FLAG = '--ros-args'
END_TOKEN = '--'
LOG_SEVERITIES = ('unset', 'debug', 'info', 'warn', 'error', 'fatal')
_LOG_FLAGS = {'stdout-logs': 'stdout_logs', 'rosout-logs': 'rosout_logs',
              'external-lib-logs': 'external_lib_logs'}

# rcl's lexemes, tried in this order at each position (see rcl/lexer.c).
_LEXEMES = re.compile(
    r'(?P<TILDE_SLASH>~/)|(?P<URL_SERVICE>rosservice://)|(?P<URL_TOPIC>rostopic://)'
    r'|(?P<SEPARATOR>:=)|(?P<COLON>:)|(?P<NODE>__node|__name)|(?P<NS>__ns)|(?P<NONE>__)'
    r'|(?P<BR>\\[1-9])|(?P<TOKEN>(?:[a-zA-Z]_?|_)(?:[0-9a-zA-Z]_?)*)'
    r'|(?P<SLASH>/)|(?P<WILD_MULTI>\*\*)|(?P<WILD_ONE>\*)|(?P<DOT>\.)')


class _Lexer:
    """Lookahead over rcl lexemes of one argument."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0

    def _lex(self, pos: int) -> tuple[str, int]:
        if pos >= len(self.text):
            return 'EOF', pos
        match = _LEXEMES.match(self.text, pos)
        if match is None or match.lastgroup == 'NONE':
            return 'NONE', pos + 1
        return str(match.lastgroup), match.end()

    def peek(self) -> str:
        return self._lex(self.pos)[0]

    def peek2(self) -> tuple[str, str]:
        first, end = self._lex(self.pos)
        return first, self._lex(end)[0]

    def accept(self) -> str:
        start = self.pos
        self.pos = self._lex(self.pos)[1]
        return self.text[start:self.pos]

    def expect(self, kind: str, what: str) -> str:
        if self.peek() != kind:
            rest = self.text[self.pos:]
            found = repr(rest) if rest else 'the end'
            raise ArgumentError(f'expected {what} at index {self.pos}, found {found}')
        return self.accept()

    def node_prefix(self) -> str | None:
        if self.peek2() != ('TOKEN', 'COLON'):
            return None
        node = self.accept()
        self.accept()
        return node


def _name_token(lex: _Lexer, replacement: bool) -> None:
    kind = lex.peek()
    if kind == 'TOKEN':
        lex.accept()
    elif kind == 'BR' and replacement:
        raise ArgumentError('Backreferences are not implemented')
    elif kind in ('WILD_ONE', 'WILD_MULTI') and not replacement:
        raise ArgumentError(f"Wildcard '{'*' if kind == 'WILD_ONE' else '**'}' is not "
                            'implemented')
    else:
        lex.expect('TOKEN', 'a name token')


def _name(lex: _Lexer, end: str, replacement: bool) -> str:
    start = lex.pos
    if lex.peek() in ('TILDE_SLASH', 'SLASH'):
        lex.accept()
    _name_token(lex, replacement)
    while lex.peek() != end:
        lex.expect('SLASH', "'/'" if end == 'EOF' else "'/' or ':='")
        _name_token(lex, replacement)
    return lex.text[start:lex.pos]


def parse_remap_rule(text: str) -> Remap:
    """Parse one remap rule; raise ArgumentError saying what is wrong with it."""
    lex = _Lexer(text)
    node = lex.node_prefix()
    head = lex.peek()
    if head == 'NODE':
        lex.accept()
        lex.expect('SEPARATOR', "':='")
        return Remap(node, '__node', lex.expect('TOKEN', 'a valid node name') + _rest(lex),
                     RemapKind.NODENAME)
    if head == 'NS':
        lex.accept()
        lex.expect('SEPARATOR', "':='")
        start = lex.pos
        lex.expect('SLASH', "a fully qualified namespace ('/')")
        while lex.peek() == 'TOKEN':
            lex.accept()
            if lex.peek() != 'SLASH':
                break
            lex.accept()
        _rest(lex)
        return Remap(node, '__ns', text[start:], RemapKind.NAMESPACE)
    kind = RemapKind.TOPIC | RemapKind.SERVICE
    if head in ('URL_TOPIC', 'URL_SERVICE'):
        kind = RemapKind.TOPIC if head == 'URL_TOPIC' else RemapKind.SERVICE
        lex.accept()
    src = _name(lex, 'SEPARATOR', replacement=False)
    lex.expect('SEPARATOR', "':='")
    dst = _name(lex, 'EOF', replacement=True)
    return Remap(node, src, dst, kind)


def _rest(lex: _Lexer) -> str:
    lex.expect('EOF', 'the end of the rule')
    return ''


def parse_param_rule(text: str) -> ParamOverride:
    """Parse one ``[node:]name:=value`` rule, typing the value as rcl does."""
    lex = _Lexer(text)
    node = lex.node_prefix()
    start = lex.pos
    while True:
        if lex.peek() not in ('TOKEN', 'SLASH'):
            _name_token(lex, replacement=False)
        while lex.peek() in ('TOKEN', 'SLASH'):
            lex.accept()
        if lex.peek() == 'SEPARATOR':
            break
        lex.expect('DOT', "'.' or ':='")
    name = text[start:lex.pos]
    lex.accept()
    try:
        value = parse_yaml_value(text[lex.pos:])
    except ParameterError as err:
        raise ArgumentError(str(err)) from None
    return ParamOverride(node, name, value)


def _parse_log_level(text: str) -> tuple[str | None, str]:
    logger, sep, level = text.rpartition(':=')
    if sep and not logger:
        raise ArgumentError('Argument has an invalid logger item that name is empty')
    level = level.lower()
    level = 'warn' if level == 'warning' else level
    if level not in LOG_SEVERITIES:
        raise ArgumentError(f'Argument does not use a valid severity level: {text!r} (one of '
                            f'{", ".join(LOG_SEVERITIES)})')
    return (logger or None), level


@dataclass(frozen=True)
class RosArgs:
    """ROS arguments of one command line, in the order given."""

    param_sources: tuple[ParamOverride | ParamFile, ...] = ()
    remaps: tuple[Remap, ...] = ()
    log_levels: tuple[tuple[str | None, str], ...] = ()
    enclave: str | None = None
    log_file_name: str | None = None
    log_config_file: str | None = None
    stdout_logs: bool = True
    rosout_logs: bool = True
    external_lib_logs: bool = True

    @property
    def parameters(self) -> tuple[ParamOverride, ...]:
        """``-p`` rules as ``(node or None, name, value)``, in order."""
        return tuple(s for s in self.param_sources if isinstance(s, ParamOverride))

    @property
    def param_files(self) -> tuple[str, ...]:
        """``--params-file`` paths, in order."""
        return tuple(s.path for s in self.param_sources if isinstance(s, ParamFile))

    @property
    def node_name(self) -> str | None:
        """Replacement of the first ``__node`` rule for every node, if any."""
        return next((r.dst for r in self.remaps
                     if r.kind == RemapKind.NODENAME and r.node is None), None)

    @property
    def namespace(self) -> str | None:
        """Replacement of the first ``__ns`` rule for every node, if any."""
        return next((r.dst for r in self.remaps
                     if r.kind == RemapKind.NAMESPACE and r.node is None), None)

    @property
    def log_level(self) -> str | None:
        """Default log level (the last ``--log-level LEVEL`` without a logger name)."""
        return next((lvl for name, lvl in reversed(self.log_levels) if name is None), None)


_Handler = Callable[[RosArgs, str], RosArgs]


def _add_param(args: RosArgs, value: str) -> RosArgs:
    return replace(args, param_sources=(*args.param_sources, parse_param_rule(value)))


def _add_file(args: RosArgs, value: str) -> RosArgs:
    return replace(args, param_sources=(*args.param_sources, ParamFile(value)))


def _add_remap(args: RosArgs, value: str) -> RosArgs:
    return replace(args, remaps=(*args.remaps, parse_remap_rule(value)))


def _add_log_level(args: RosArgs, value: str) -> RosArgs:
    return replace(args, log_levels=(*args.log_levels, _parse_log_level(value)))


_VALUED: dict[str, tuple[str, str, _Handler]] = {
    '-p': ('parameter override rule', 'No parameter override rule found.', _add_param),
    '--param': ('parameter override rule', 'No parameter override rule found.', _add_param),
    '-r': ('remap rule', 'No remap rule found.', _add_remap),
    '--remap': ('remap rule', 'No remap rule found.', _add_remap),
    '--params-file': ('params file', 'No file path provided.', _add_file),
    '--log-level': ('log level', 'No log level provided.', _add_log_level),
    '-e': ('enclave name', 'No enclave path provided.', lambda a, v: replace(a, enclave=v)),
    '--enclave': ('enclave name', 'No enclave path provided.',
                  lambda a, v: replace(a, enclave=v)),
    '--log-file-name': ('log file name prefix', 'No string prefix provided.',
                        lambda a, v: replace(a, log_file_name=v)),
    '--log-config-file': ('log configuration file', 'No file path provided.',
                          lambda a, v: replace(a, log_config_file=v)),
}


def _log_flag(arg: str) -> tuple[str, bool] | None:
    for prefix, enabled in (('--enable-', True), ('--disable-', False)):
        if arg.startswith(prefix) and arg[len(prefix):] in _LOG_FLAGS:
            return _LOG_FLAGS[arg[len(prefix):]], enabled
    return None


def _ros_arg(args: RosArgs, argv: Sequence[str], i: int) -> tuple[RosArgs, int] | None:
    """Parse the ROS argument at ``argv[i]``; return the new args and the next index."""
    arg = argv[i]
    if arg in _VALUED:
        what, missing, handler = _VALUED[arg]
        if i + 1 >= len(argv):
            raise ArgumentError(f"Couldn't parse trailing {arg} flag. {missing}")
        try:
            return handler(args, argv[i + 1]), i + 2
        except ArgumentError as err:
            raise ArgumentError(
                f"Couldn't parse {what}: '{arg} {argv[i + 1]}'. Error: {err}") from None
    flag = _log_flag(arg)
    if flag is not None:
        field, enabled = flag
        if field == 'stdout_logs':
            return replace(args, stdout_logs=enabled), i + 1
        if field == 'rosout_logs':
            return replace(args, rosout_logs=enabled), i + 1
        return replace(args, external_lib_logs=enabled), i + 1
    return None


def _split(argv: Sequence[str]) -> tuple[RosArgs, list[str], list[str]]:
    args = RosArgs()
    others: list[str] = []
    unknown: list[str] = []
    in_ros, i = False, 0
    while i < len(argv):
        arg = argv[i]
        if arg == ROS_ARGS_FLAG:
            in_ros, i = True, i + 1
        elif in_ros and arg == END_TOKEN:
            in_ros, i = False, i + 1
        elif in_ros:
            parsed = _ros_arg(args, argv, i)
            if parsed is None:
                unknown.append(arg)
                i += 1
            else:
                args, i = parsed
        else:
            try:
                rule = parse_remap_rule(arg)
            except ArgumentError:
                others.append(arg)
            else:
                _logger.warning("Found remap rule '%s'. This syntax is deprecated. Use "
                                "'--ros-args --remap %s' instead.", arg, arg)
                args = replace(args, remaps=(*args.remaps, rule))
            i += 1
    return args, others, unknown


def parse_ros_args(argv: Sequence[str]) -> tuple[RosArgs, list[str]]:
    """
    Split ``argv`` into its ROS arguments and the rest (the program name, if given, included).

    Raises ArgumentError naming the argument when a ROS argument is malformed or unknown.
    """
    args, others, unknown = _split(argv)
    if unknown:
        raise ArgumentError(f'Found unknown ROS arguments: {unknown!r}')
    return args, others


def remove_ros_args(argv: Sequence[str]) -> list[str]:
    """Only the non-ROS arguments of ``argv``, like ``rclpy.utilities.remove_ros_args``."""
    return parse_ros_args(argv)[1]
