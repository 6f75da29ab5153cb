"""
CPU of a process tree from /proc: per-process samples, named by what each process runs.

Linux only. ``ProcessTree(root).sample()`` reads every descendant of ``root`` (itself included);
``cpu_between(t0, t1)`` then gives each named process's CPU seconds in that wall interval, from
the first and last samples inside it. Used by bench/stack_cpu.py; stdlib only.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
import os
from pathlib import Path
import re
import time


TICK = os.sysconf('SC_CLK_TCK')


@dataclass
class Proc:
    """One process's CPU samples: (wall time, CPU seconds)."""

    pid: int
    name: str
    samples: list[tuple[float, float]] = field(default_factory=list)

    def cpu_between(self, t0: float, t1: float) -> float:
        """CPU seconds from the last sample at or before ``t0`` (or the first) to ``t1``."""
        before = [s for s in self.samples if s[0] <= t0]
        start = before[-1][1] if before else 0.0     # born inside the interval: from 0
        end = [s for s in self.samples if s[0] <= t1]
        return max(0.0, end[-1][1] - start) if end else 0.0


def _stat(pid: int) -> tuple[int, float] | None:
    """(parent pid, CPU seconds) of a live process, or None."""
    try:
        raw = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    fields = raw[raw.rindex(')') + 2:].split()
    return int(fields[1]), (int(fields[11]) + int(fields[12])) / TICK


def _name(pid: int) -> str:
    """A short name: the executable a Python process runs, the ``worm`` verb, or comm."""
    try:
        argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
        comm = Path(f'/proc/{pid}/comm').read_text().strip()
    except OSError:
        return '?'
    args = [a.decode(errors='replace') for a in argv if a]
    if not args:
        return comm
    if Path(args[0]).name.startswith('python'):
        args = args[1:]
        if args[:1] == ['-m'] and len(args) > 1:
            args = args[1:]
        elif args[:1] == ['-c']:
            # Our launcher's form of an entry point (worm_cli.verbs.run): its script name.
            named = re.search(r"sys\.argv\[0\] = '([^']+)'", args[1] if len(args) > 1 else '')
            return named.group(1) if named else 'python -c'
    if not args:
        return comm
    head = Path(args[0]).name
    if head == 'worm_cli.verbs.run' and len(args) > 2:
        return args[2]
    if head in ('worm', 'worm_cli.cli') and len(args) > 1:
        return f'worm {args[1]}'
    return head


class ProcessTree:
    """Samples every descendant of ``root``; processes that exit keep their last sample."""

    def __init__(self, root: int) -> None:
        self.root = root
        self.procs: dict[int, Proc] = {}

    def sample(self) -> None:
        """One sample of every live descendant."""
        now = time.monotonic()
        stats = {}
        for entry in os.scandir('/proc'):
            if entry.name.isdigit():
                stat = _stat(int(entry.name))
                if stat is not None:
                    stats[int(entry.name)] = stat
        tree = {self.root}
        grew = True
        while grew:
            new = {pid for pid, (ppid, _) in stats.items() if ppid in tree} - tree
            tree |= new
            grew = bool(new)
        for pid in tree & stats.keys():
            proc = self.procs.get(pid)
            if proc is None:
                proc = self.procs[pid] = Proc(pid, _name(pid))
            proc.samples.append((now, stats[pid][1]))

    def by_name(self, t0: float, t1: float) -> dict[str, float]:
        """CPU seconds per process name (summed over processes of one name) in [t0, t1]."""
        cpu: dict[str, float] = defaultdict(float)
        for proc in self.procs.values():
            cpu[proc.name] += proc.cpu_between(t0, t1)
        return dict(cpu)
