"""
The view's CPU at the demo's rates, with one Foxglove client subscribed to everything.

    .venv/bin/python bench/view_cpu.py [--cycles 3] [--runtime rclpy|dds] [--json]

Starts the view node (``worm run worm_view view``, port 0) in a private domain on loopback, then
``worm demo`` beside it (the whole emulated stack: virtual bus, bus node, twin, planner,
controller, recorder, launcher, the demo itself) as bench/stack_cpu.py does, and one protocol
client (foxglove.sdk.v1, websockets) that subscribes to every channel the view advertises and
counts what it receives. The view's process is sampled from /proc; its CPU is taken over the
gait (the demo's ``[demo] gait:`` line to ``launch stopped``), as a percentage of one core, with
the client's message rates over the same interval. Target (docs/view.md): <= 5 % of a core.

In the same run, beside the view, the floor: bench/topic_sink.py, a node on the same runtime
that subscribes raw to the same topics and only counts them (what receiving those messages in
Python costs, before the view's own work), sampled over the same interval.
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
from stack_cpu import Demo


BIN = Path(sys.executable).parent
TARGET_PERCENT = 5.0


class Client(threading.Thread):
    """Subscribes to every advertised channel; counts messages per topic with their times."""

    def __init__(self, url: str) -> None:
        super().__init__(daemon=True)
        self.url = url
        self.received: dict[str, list[float]] = {}
        self.stop = threading.Event()
        self.error: str | None = None

    def run(self) -> None:
        """Connect, subscribe to what is advertised, count until stopped."""
        from websockets.sync.client import connect
        try:
            with connect(self.url, subprotocols=['foxglove.sdk.v1'], max_size=None) as ws:
                self._loop(ws)
        except Exception as err:  # reported with the figures
            self.error = f'{type(err).__name__}: {err}'

    def _loop(self, ws: Any) -> None:
        topics: dict[int, str] = {}
        subscribed: dict[int, int] = {}     # channel id -> subscription id
        next_id = 1
        while not self.stop.is_set():
            try:
                frame = ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg['op'] == 'advertise':
                    subs = []
                    for c in msg['channels']:
                        topics[next_id] = c['topic']
                        subscribed[c['id']] = next_id
                        subs.append({'id': next_id, 'channelId': c['id']})
                        next_id += 1
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
                elif msg['op'] == 'status' and 'Unknown channel ID' in msg.get('message', ''):
                    channel = int(msg['message'].rsplit(' ', 1)[1])   # the SDK's race: again
                    if channel in subscribed:
                        ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                            {'id': subscribed[channel], 'channelId': channel}]}))
            elif frame[0] == 0x01:
                sub = int.from_bytes(frame[1:5], 'little')
                self.received.setdefault(topics.get(sub, str(sub)), []).append(time.monotonic())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--cycles', type=int, default=3)
    parser.add_argument('--runtime', choices=['rclpy', 'dds'], default=None,
                        help='WORM_RUNTIME of the view and the stack (default: as the shell)')
    parser.add_argument('--period', type=float, default=0.25, help='/proc sampling period [s]')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args()
    env = dict(os.environ, ROS_DOMAIN_ID=str(180 + os.getpid() % 20),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    if args.runtime:
        env['WORM_RUNTIME'] = args.runtime
    view = subprocess.Popen([str(BIN / 'worm'), 'run', 'worm_view', 'view', '--ros-args',
                             '-p', 'port:=0'], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    tree = ProcessTree(view.pid)
    sink = subprocess.Popen([sys.executable, str(Path(__file__).with_name('topic_sink.py'))],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    sink_tree = ProcessTree(sink.pid)
    lines: list[str] = []
    up = threading.Event()
    url: list[str] = []

    def read() -> None:
        assert view.stdout is not None
        for line in view.stdout:
            lines.append(line)
            found = re.search(r'view up: (ws://\S+)', line)
            if found:
                url.append(found.group(1))
                up.set()
    threading.Thread(target=read, daemon=True).start()
    sampling = threading.Event()

    def sample() -> None:
        while not sampling.wait(args.period):
            tree.sample()
            sink_tree.sample()
    threading.Thread(target=sample, daemon=True).start()
    try:
        if not up.wait(30):
            print('view did not come up:\n' + ''.join(lines), file=sys.stderr)
            return 1
        client = Client(url[0])
        client.start()
        out = Path(tempfile.mkdtemp(prefix='view-cpu-'))
        demo = Demo(args.cycles, out / 'demo', env, args.period)
        whole = demo.wait(timeout=60 + 10 * args.cycles)
        tree.sample()
        sink_tree.sample()
        client.stop.set()
        client.join(timeout=5)
    finally:
        sampling.set()
        for proc in (view, sink):
            proc.terminate()
        view.wait(timeout=20)
        sink_out = sink.communicate(timeout=20)[0]
    if whole['exit'] != 0 or 'gait' not in demo.marks or 'stopped' not in demo.marks:
        print(f'worm demo exited {whole["exit"]}:\n' + ''.join(demo.lines[-20:]),
              file=sys.stderr)
        return 1
    (g0, _), (g1, _) = demo.marks['gait'], demo.marks['stopped']
    view_cpu = sum(p.cpu_between(g0, g1) for p in tree.procs.values())
    sink_cpu = sum(p.cpu_between(g0, g1) for p in sink_tree.procs.values())
    sink_said = re.search(r'sink received (\d+) messages on (\d+) topics', sink_out)
    stack_cpu = sum(demo.tree.by_name(g0, g1).values())
    rates = {topic: sum(g0 <= t <= g1 for t in times) / (g1 - g0)
             for topic, times in sorted(client.received.items())}
    result = {
        'runtime': env.get('WORM_RUNTIME', 'default'), 'cycles': args.cycles,
        'gait_s': g1 - g0, 'view_cpu_percent': 100 * view_cpu / (g1 - g0),
        'stack_cpu_percent': 100 * stack_cpu / (g1 - g0),
        'floor_cpu_percent': 100 * sink_cpu / (g1 - g0),
        'floor_topics': int(sink_said.group(2)) if sink_said else None,
        'view_processes': sorted({p.name for p in tree.procs.values()}),
        'client_rates_hz': rates, 'client_messages_per_s': sum(rates.values()),
        'client_error': client.error, 'demo_out': str(out / 'demo'),
        'target_percent': TARGET_PERCENT,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f'runtime {result["runtime"]}, {args.cycles} cycles, gait {result["gait_s"]:.1f} s')
    print(f'view CPU during the gait: {result["view_cpu_percent"]:.1f} % of a core '
          f'(target <= {TARGET_PERCENT:g} %); the rest of the stack: '
          f'{result["stack_cpu_percent"]:.0f} %')
    print(f'floor in the same run, a node only receiving the same topics raw '
          f'(bench/topic_sink.py, {result["floor_topics"]} topics): '
          f'{result["floor_cpu_percent"]:.1f} % of a core; the view above it: '
          f'{result["view_cpu_percent"] - result["floor_cpu_percent"]:.1f} points')
    print(f'client received {result["client_messages_per_s"]:.0f} messages/s:')
    for topic, rate in rates.items():
        print(f'  {topic:32} {rate:6.1f} Hz')
    if client.error:
        print(f'client error: {client.error}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
