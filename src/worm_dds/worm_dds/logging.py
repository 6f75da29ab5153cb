"""
Loggers with rclpy's API (``node.get_logger()``) on top of the stdlib ``logging`` module.

Output follows rcutils' default format, ``[SEVERITY] [seconds.nanoseconds] [name]: message``, on
stderr. The pure cores log with stdlib ``logging``; the same handler formats their records.
Filters as in rclpy: ``throttle_duration_sec``, ``once`` and ``skip_first``, kept per call site.
"""

from __future__ import annotations

from enum import IntEnum
import logging
import sys
import threading
import time
from typing import Any


__all__ = ['LoggingSeverity', 'RcutilsLogger', 'configure', 'get_logger']

_NAMES = {10: 'DEBUG', 20: 'INFO', 30: 'WARN', 40: 'ERROR', 50: 'FATAL'}


class LoggingSeverity(IntEnum):
    """rcutils log severities (same numbers as the stdlib levels)."""

    UNSET = 0
    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


class _RcutilsFormatter(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        stamp = f'{int(record.created)}.{int(record.created % 1 * 1e9):09d}'
        severity = _NAMES.get(record.levelno, record.levelname)
        text = f'[{severity}] [{stamp}] [{record.name}]: {record.getMessage()}'
        if record.exc_info:
            text += '\n' + self.formatException(record.exc_info)
        return text


_configured = False


def configure(levels: dict[str | None, str] | None = None) -> None:
    """Install the rcutils-format handler on the root logger and apply ``--log-level`` values."""
    global _configured
    root = logging.getLogger()
    if not _configured:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(_RcutilsFormatter())
        root.handlers = [handler]
        root.setLevel(logging.INFO)
        _configured = True
    for name, level in (levels or {}).items():
        value = LoggingSeverity[level.upper().replace('WARNING', 'WARN')]
        logging.getLogger(name).setLevel(int(value))


#: rclpy's logging filter parameters (Throttle, SkipFirst, Once).
_FILTER_PARAMS = ('throttle_duration_sec', 'throttle_time_source_type', 'skip_first', 'once')


def _passes(site: dict[str, Any], filters: tuple[str, ...], params: dict[str, Any]) -> bool:
    """The filters' verdict for one more call from ``site`` (its state updated)."""
    site['count'] += 1
    if 'once' in filters and site['count'] > 1:
        return False
    if 'skip_first' in filters and site['count'] == 1:
        return False
    if 'throttle_duration_sec' in filters:
        now = time.monotonic()
        if site['last'] is not None and now - site['last'] < float(
                params['throttle_duration_sec']):
            return False
        site['last'] = now
    return True


class RcutilsLogger:
    """A named logger with rclpy's methods and per-call-site filters."""

    def __init__(self, name: str = '') -> None:
        self.name = name
        self._logger = logging.getLogger(name or None)
        self._lock = threading.Lock()
        self._sites: dict[tuple[str, str, int, int], dict[str, Any]] = {}

    def get_child(self, name: str) -> RcutilsLogger:
        """Logger ``<this>.<name>``."""
        if not name:
            raise ValueError('Child logger name must not be empty.')
        return RcutilsLogger(f'{self.name}.{name}' if self.name else name)

    def set_level(self, level: int) -> None:
        """Set this logger's severity threshold."""
        self._logger.setLevel(int(level))

    def get_effective_level(self) -> LoggingSeverity:
        """The effective severity threshold."""
        return LoggingSeverity(self._logger.getEffectiveLevel())

    def is_enabled_for(self, severity: int) -> bool:
        """True if a message of ``severity`` would be logged."""
        return self._logger.isEnabledFor(int(severity))

    def _should_log(self, severity: int, kwargs: dict[str, Any]) -> bool:
        """
        Apply the call site's filters; a call site keeps its severity and filters, as in rclpy.

        rclpy keys a context by the caller (function, file, line, bytecode offset) and raises
        ValueError when a later call from the same place changes the severity, the filters or
        their parameters: ``log = info if ok else warning; log(text)`` fails there, so it fails
        here too.
        """
        params = {k: kwargs.pop(k) for k in _FILTER_PARAMS if k in kwargs}
        if kwargs:
            raise TypeError(f'unsupported logging filter(s): {", ".join(sorted(kwargs))}')
        filters = tuple(f for f in ('throttle_duration_sec', 'skip_first', 'once')
                        if params.get(f))
        frame = sys._getframe(3)
        key = (frame.f_code.co_name, frame.f_code.co_filename, frame.f_lineno, frame.f_lasti)
        with self._lock:
            site = self._sites.get(key)
            if site is None:
                site = self._sites[key] = {'severity': severity, 'filters': filters,
                                           'params': params, 'count': 0, 'last': None}
            elif severity != site['severity']:
                raise ValueError('Logger severity cannot be changed between calls.')
            elif filters != site['filters']:
                raise ValueError('Requested logging filters cannot be changed between calls.')
            elif params != site['params']:
                raise ValueError('Logging filter parameters cannot be changed between calls.')
            return _passes(site, filters, params)

    def log(self, message: Any, severity: int, **kwargs: Any) -> bool:
        """Log ``message`` at ``severity``; returns True if it was logged."""
        return self._at(LoggingSeverity(int(severity)), message, kwargs)

    def _at(self, severity: LoggingSeverity, message: Any, kwargs: dict[str, Any]) -> bool:
        if not self._logger.isEnabledFor(int(severity)):
            return False
        if not self._should_log(int(severity), kwargs):
            return False
        self._logger.log(int(severity), '%s', message)
        return True

    def debug(self, message: Any, **kwargs: Any) -> bool:
        """Log at DEBUG."""
        return self._at(LoggingSeverity.DEBUG, message, kwargs)

    def info(self, message: Any, **kwargs: Any) -> bool:
        """Log at INFO."""
        return self._at(LoggingSeverity.INFO, message, kwargs)

    def warning(self, message: Any, **kwargs: Any) -> bool:
        """Log at WARN."""
        return self._at(LoggingSeverity.WARN, message, kwargs)

    warn = warning

    def error(self, message: Any, **kwargs: Any) -> bool:
        """Log at ERROR."""
        return self._at(LoggingSeverity.ERROR, message, kwargs)

    def fatal(self, message: Any, **kwargs: Any) -> bool:
        """Log at FATAL."""
        return self._at(LoggingSeverity.FATAL, message, kwargs)


def get_logger(name: str) -> RcutilsLogger:
    """The logger called ``name``."""
    return RcutilsLogger(name)
