"""
The whole emulated stack's CPU, the twin's real time and the topic rates, in one run.

    .venv/bin/python bench/stack_cpu.py [--cycles 3] [--load K] [--runs 1] [--runtime rclpy,dds]
                                        [--json]

Runs ``worm demo`` (the emulated scenario headless, recorder on: virtual bus, bus node, twin,
planner, controller, recorder, launcher and ``worm demo`` itself) for ``--cycles`` gait cycles
as a user runs it, samples every process of its tree from /proc, and reads the bag afterwards:
the twin's loop diagnostics (real-time factor per window, dropped time, tick cost) and each
topic's rate during the gait. The whole run's (user + sys) / wall is taken from the kernel's
rusage of the demo and all it waited for, as ``/usr/bin/time`` counts it.

In the same run, before the stack, a baseline: a raw cyclonedds-python JointState writer and
reader pair at 50 Hz (IdlStruct types, ``write``, a WaitSet and ``take``), each in its own
process. ``--load K`` keeps K cores busy with a CPU hog during the stack's run. ``--runtime``
runs the demo once per runtime and run (``WORM_RUNTIME``: rclpy, dds; ``rclpy/single`` and
``rclpy/events`` also set ``WORM_EXECUTOR``), in turn, so they stand in one table; the default is
rclpy and dds where rclpy can run the nodes, else dds. Loopback only, in a
private domain. Prints a table of figures against the targets of docs/bringup.md.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any


sys.path.insert(0, str(Path(__file__).resolve().parent))
from proc_cpu import ProcessTree
from stack_bag import bag_figures


HERE = Path(__file__).resolve()
BIN = Path(sys.executable).parent
BASELINE_S = 10.0


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(150 + os.getpid() % 30)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return env


# --- baseline: raw cyclonedds-python at 50 Hz ---------------------------------------------
def raw_endpoint(role: str, seconds: float) -> None:
    """A raw cyclonedds JointState writer or reader (a child process of the baseline)."""
    from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from worm_dds.config import cyclone_config, discovery_options
    from worm_dds.typesupport import message_class
    domain_id = int(os.environ['ROS_DOMAIN_ID'])
    Domain(domain_id, cyclone_config(discovery_options()))   # loopback, as our nodes
    dp = DomainParticipant(domain_id)
    cls = message_class('sensor_msgs/msg/JointState')
    topic = Topic(dp, 'rt/baseline/joint_states', cls)
    names = [f'joint_{i}' for i in range(1, 6)]
    count = 0
    if role == 'writer':
        writer = DataWriter(dp, topic)
        while not writer.get_matched_subscriptions():     # set-up is not the steady cost
            time.sleep(0.01)
        print('ready', flush=True)
        end = time.monotonic() + seconds
        next_t = time.monotonic()
        while time.monotonic() < end:
            stamp = time.time_ns()
            msg = cls(name=names, position=[0.1 * k for k in range(5)], velocity=[0.0] * 5,
                      effort=[])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
            writer.write(msg)
            count += 1
            next_t += 0.02
            time.sleep(max(0.0, next_t - time.monotonic()))
    else:
        reader = DataReader(dp, topic)
        waitset = WaitSet(dp)
        waitset.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))
        waitset.wait(30 * 10**9)                          # the first sample
        print('ready', flush=True)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            waitset.wait(10**8)
            count += sum(1 for s in reader.take(N=16) if s.sample_info.valid_data)
    print(json.dumps({'role': role, 'count': count}), flush=True)


def baseline(env: dict[str, str], seconds: float) -> dict[str, Any]:
    """CPU [% of a core] of the raw writer and reader over ``seconds`` of steady traffic."""
    procs = [subprocess.Popen([sys.executable, str(HERE), '--raw', role, str(seconds + 2)],
                              env=env, stdout=subprocess.PIPE, text=True)
             for role in ('writer', 'reader')]
    trees = [ProcessTree(p.pid) for p in procs]
    for p in procs:          # imports, start-up and discovery are not the steady cost
        assert p.stdout is not None and p.stdout.readline().strip() == 'ready'
    time.sleep(1.0)
    for tree in trees:
        tree.sample()
    time.sleep(seconds)
    for tree in trees:
        tree.sample()
    counts = [json.loads(p.communicate(timeout=30)[0].strip().splitlines()[-1])['count']
              for p in procs]
    cpu = []
    for tree in trees:       # from the first sample to the last, of the one process
        (t0, c0), (t1, c1) = tree.procs[tree.root].samples[0], tree.procs[tree.root].samples[-1]
        cpu.append(100 * (c1 - c0) / (t1 - t0))
    return {'writer_percent': cpu[0], 'reader_percent': cpu[1], 'pair_percent': sum(cpu),
            'sent': counts[0], 'received': counts[1]}


# --- the start-up floor ------------------------------------------------------------------------
#: What each process of the demo imports before any code of ours runs (the launcher and the
#: demo itself: the launch verb's; the twin: pybullet too).
FLOOR_IMPORTS = {
    'worm demo': 'numpy, yaml, cyclonedds.domain, rosbags.typesys',
    'worm launch': 'yaml',
    'virtual_bus': 'serial',
    'bus': 'numpy, yaml, serial, cyclonedds.domain, rosbags.typesys',
    'twin': 'numpy, yaml, pybullet, cyclonedds.domain, rosbags.typesys',
    'planner': 'numpy, yaml, cyclonedds.domain, rosbags.typesys',
    'controller': 'numpy, yaml, cyclonedds.domain, rosbags.typesys',
    'record': 'numpy, yaml, cyclonedds.domain, rosbags.typesys, rosbags.rosbag2',
}
#: Under rclpy a node imports rclpy and its message packages instead of the DDS backend.
RCLPY_IMPORTS = 'rclpy.node, sensor_msgs.msg, diagnostic_msgs.msg, worm_msgs.msg'


def floor_imports(runtime: str) -> dict[str, str]:
    """FLOOR_IMPORTS of the processes that run on ``runtime``."""
    if not runtime.startswith('rclpy'):
        return FLOOR_IMPORTS
    return {name: mods.replace('cyclonedds.domain, rosbags.typesys', RCLPY_IMPORTS)
            for name, mods in FLOOR_IMPORTS.items()}


def startup_floor(env: dict[str, str]) -> dict[str, float]:
    """Wall time for the demo's processes to start Python and import their libraries at once."""
    t0 = time.monotonic()
    procs = [subprocess.Popen([sys.executable, '-c', f'import {mods}'], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for mods in floor_imports(env.get('WORM_RUNTIME', 'dds')).values()]
    usage = 0.0
    for p in procs:
        _, _, ru = os.wait4(p.pid, 0)
        usage += ru.ru_utime + ru.ru_stime
    return {'wall_s': time.monotonic() - t0, 'cpu_s': usage}


#: A node's start-up line in the launch log: its wall-clock stamp and name.
_UP_LINE = re.compile(r'\[(\d+\.\d+)\] \[worm\.(\w+)\]: (\w+) up\b')


def nodes_up(log: Path, launch: tuple[float, float] | None) -> float | None:
    """Seconds from the launch's start to the last of the nodes' ``<node> up`` lines."""
    if launch is None or not log.exists():
        return None
    stamps = [float(m.group(1)) for m in _UP_LINE.finditer(log.read_text(errors='replace'))
              if m.group(2) == m.group(3)]
    return max(stamps) - launch[1] if stamps else None


# --- the stack ---------------------------------------------------------------------------
class Demo:
    """``worm demo`` as a child: its lines with their times, /proc samples of its tree."""

    def __init__(self, cycles: int, out: Path, env: dict[str, str], period: float) -> None:
        self.t_start = time.monotonic()
        self.wall_start = time.time()
        self.proc = subprocess.Popen([str(BIN / 'worm'), 'demo', '--cycles', str(cycles),
                                      '--out', str(out)], env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.tree = ProcessTree(self.proc.pid)
        self.marks: dict[str, tuple[float, float]] = {}
        self.up_s: float | None = None
        self.lines: list[str] = []
        self._period = period
        self._done = threading.Event()
        self._threads = [threading.Thread(target=f, daemon=True)
                         for f in (self._read, self._sample)]
        for t in self._threads:
            t.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line)
            for key, text in (('launch', '[demo] starting: worm launch'), ('up', 'system up'),
                              ('gait', '[demo] gait: '), ('stopped', 'launch stopped')):
                if text in line and key not in self.marks:
                    if key == 'gait' and 'cycles, step' not in line:
                        continue
                    self.marks[key] = (time.monotonic(), time.time())
                    if key == 'up':   # the demo's own figure, timed from the launch
                        self.up_s = float(line.split('system up in ')[1].split(' s')[0])

    def _sample(self) -> None:
        while not self._done.wait(self._period):
            self.tree.sample()

    def wait(self, timeout: float) -> dict[str, float]:
        """Wait for the demo; its exit code, wall time and (user + sys) of it and its tree."""
        deadline = time.monotonic() + timeout
        while True:
            pid, status, usage = os.wait4(self.proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                self.proc.kill()
            time.sleep(0.05)
        wall = time.monotonic() - self.t_start
        self._done.set()
        for t in self._threads:
            t.join(timeout=5)
        self.proc.returncode = os.waitstatus_to_exitcode(status)
        return {'exit': self.proc.returncode, 'wall_s': wall,
                'cpu_s': usage.ru_utime + usage.ru_stime}


def run_stack(cycles: int, load: int, env: dict[str, str], period: float) -> dict[str, Any]:
    """One demo run under ``load`` hog cores, on ``env``'s WORM_RUNTIME: every figure."""
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(load)]
    out = Path(tempfile.mkdtemp(prefix='stack-cpu-'))
    try:
        floor = startup_floor(env)     # under the same load, right before the stack
        demo = Demo(cycles, out / 'demo', env, period)
        whole = demo.wait(timeout=60 + 10 * cycles)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    if whole['exit'] != 0 or 'gait' not in demo.marks or 'stopped' not in demo.marks:
        tail = ''.join(demo.lines[-20:])
        return {'error': f'worm demo exited {whole["exit"]}', 'output': tail, **whole}
    (g0, w0), (g1, w1) = demo.marks['gait'], demo.marks['stopped']
    up = demo.marks['up'][0] if 'up' in demo.marks else None
    cpu = demo.tree.by_name(g0, g1)
    result: dict[str, Any] = {
        'runtime': env.get('WORM_RUNTIME', '') + (
            f'/{env["WORM_EXECUTOR"]}' if 'WORM_EXECUTOR' in env else ''),
        'load': load, 'cycles': cycles,
        'out': str(out / 'demo'),
        'whole': {**whole, 'cores': whole['cpu_s'] / whole['wall_s']},
        'system_up_s': demo.up_s, 'nodes_up_s': nodes_up(out / 'demo' / 'launch.log',
                                                         demo.marks.get('launch')),
        'startup_floor': floor,
        'startup_cpu_s': sum(p.cpu_between(0.0, up)
                             for p in demo.tree.procs.values()) if up is not None else None,
        'gait_s': g1 - g0,
        'gait_cpu_percent': {k: 100 * v / (g1 - g0) for k, v in sorted(cpu.items())},
    }
    result['gait_cpu_percent_total'] = sum(result['gait_cpu_percent'].values())
    result['processes'] = [{'pid': p.pid, 'name': p.name, 'cpu_s': p.samples[-1][1],
                            'startup_cpu_s': p.cpu_between(0.0, up) if up is not None else None,
                            'gait_cpu_s': p.cpu_between(g0, g1)}
                           for p in demo.tree.procs.values()]
    result.update(bag_figures(out / 'demo' / 'bag', w0, w1))
    report = out / 'demo' / 'report.json'
    if report.exists():
        result['report'] = json.loads(report.read_text())
    return result


def default_runtimes() -> list[str]:
    """Both runtimes where rclpy runs the nodes here, else the built-in one."""
    from worm_common.ros import rclpy_missing
    return ['rclpy', 'dds'] if rclpy_missing() is None else ['dds']


def runtime_env(spec: str) -> dict[str, str]:
    """The environment of a ``--runtime`` entry: rclpy, rclpy/events, rclpy/single or dds."""
    runtime, _, executor = spec.partition('/')
    if runtime not in ('rclpy', 'dds') or executor not in ('', 'events', 'single') or (
            runtime == 'dds' and executor):
        raise SystemExit(f'--runtime {spec!r}: expected rclpy, rclpy/events, rclpy/single or dds')
    return {'WORM_RUNTIME': runtime, **({'WORM_EXECUTOR': executor} if executor else {})}


def main() -> int:
    """Parse the arguments, run the baseline and the stack, print the table."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--cycles', type=int, default=3)
    p.add_argument('--load', type=int, default=0, help='cores kept busy by a CPU hog')
    p.add_argument('--runs', type=int, default=1)
    p.add_argument('--period', type=float, default=0.25, help='/proc sample period [s]')
    p.add_argument('--baseline-seconds', type=float, default=BASELINE_S)
    p.add_argument('--runtime', default=None,
                   help='comma-separated runtimes, each run in turn: rclpy (its default '
                   'executor), rclpy/events, rclpy/single (WORM_EXECUTOR) or dds (default: '
                   'rclpy,dds where rclpy can run the nodes, else dds)')
    p.add_argument('--json', action='store_true')
    p.add_argument('--raw', nargs=2, metavar=('ROLE', 'SECONDS'), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.raw:
        raw_endpoint(args.raw[0], float(args.raw[1]))
        return 0
    env = _env()
    base = baseline(env, args.baseline_seconds)
    runtimes = args.runtime.split(',') if args.runtime else default_runtimes()
    runs = [run_stack(args.cycles, args.load, {**env, **runtime_env(spec)}, args.period)
            for _ in range(args.runs) for spec in runtimes]
    result = {'baseline': base, 'runs': runs, 'nproc': os.cpu_count()}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        from stack_table import print_table
        print_table(result)
    return 0 if all('error' not in r for r in runs) else 1


if __name__ == '__main__':
    raise SystemExit(main())
