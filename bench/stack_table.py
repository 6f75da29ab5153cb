"""The table of bench/stack_cpu.py: figures of each run against the targets (docs/bringup.md)."""

from __future__ import annotations

from typing import Any

from worm_sim.config import TwinConfig


#: Issue 22's goal: the system up within this many start-up floors of the same run.
UP_FLOOR_RATIO = 1.5
#: Configured rates [Hz] of the topics the targets name: the twin node's default publish rate,
#: the bus node's 50 Hz cycle.
RATES = {'/worm/twin/joint_states': TwinConfig().publish_rate, '/worm/joint_states': 50.0}


def _row(name: str, value: str, target: str, ok: bool | None) -> None:
    mark = '' if ok is None else ('ok' if ok else 'MISSED')
    print(f'| {name} | {value} | {target} | {mark} |')


def _per_process(run: dict[str, Any], pair: float) -> None:
    cpu = run['gait_cpu_percent']
    for name, pct in sorted(cpu.items(), key=lambda kv: -kv[1]):
        target, ok = '', None
        if name in ('planner', 'controller'):
            target, ok = f'<= 2x baseline pair ({2 * pair:.1f} %)', pct <= 2 * pair
        elif name in ('record', 'virtual_bus'):
            target, ok = '<= 10 %', pct <= 10.0
        _row(f'CPU during the gait: {name}', f'{pct:.1f} %', target, ok)


def print_run(run: dict[str, Any], pair: float) -> None:
    """One run's rows."""
    if 'error' in run:
        print(f'run failed: {run["error"]}\n{run.get("output", "")}')
        return
    runtime = run.get('runtime') or 'default runtime'
    print(f'\n### {runtime}, load {run["load"]}, {run["cycles"]} cycles ({run["out"]})\n')
    print('| figure | value | target | |\n|---|---|---|---|')
    whole = run['whole']
    _row('whole demo (user + sys) / wall', f'{whole["cores"]:.2f} ({whole["cpu_s"]:.1f} s / '
         f'{whole["wall_s"]:.1f} s)', '<= 1.0', whole['cores'] <= 1.0)
    total = run['gait_cpu_percent_total']
    _row('CPU during the gait, all processes', f'{total:.0f} %', '<= 100 %', total <= 100)
    _per_process(run, pair)
    loop = run['twin_loop'] or {}
    rtf = loop.get('real_time_factor_min', float('nan'))
    mean = loop.get('real_time_factor_mean', 0.0)
    _row('twin RTF, worst window (mean)', f'{rtf:.3f} ({mean:.3f})', '>= 0.99', rtf >= 0.99)
    dropped = loop.get('dropped_s', float('nan'))
    _row('twin dropped time', f'{dropped:.3f} s', '0', dropped == 0)
    _row('twin tick mean', f'{loop.get("tick_mean_ms", 0):.2f} ms', '', None)
    for topic, want in RATES.items():
        got = run['rates_hz'].get(topic, 0.0)
        _row(f'rate {topic}', f'{got:.1f} Hz', f'>= 95 % of {want:g}', got >= 0.95 * want)
    up, floor = run['system_up_s'], run['startup_floor']
    limit = UP_FLOOR_RATIO * floor['wall_s']
    _row('system up (launch to ready: data flowing, the recorder subscribed)',
         f'{up:.1f} s ({up / floor["wall_s"]:.1f}x floor)' if up else '-',
         f'<= {UP_FLOOR_RATIO:g}x floor', up is not None and up <= limit)
    nodes = run.get('nodes_up_s')
    if nodes is not None:
        _row("nodes up (launch to the last node's 'up' line)",
             f'{nodes:.1f} s ({nodes / floor["wall_s"]:.1f}x floor)', '', None)
    _row('start-up floor: the 8 processes only starting Python and importing their libraries',
         f'{floor["wall_s"]:.1f} s ({floor["cpu_s"]:.1f} s CPU)', '', None)
    if run.get('startup_cpu_s') is not None:
        _row('CPU of all processes until up', f'{run["startup_cpu_s"]:.1f} s', '', None)
    rep = run.get('report', {})
    rms = rep.get('joints', {}).get('rms_total_rad')
    if rms is not None:
        deg = rms * 57.29577951308232
        _row('twin - hardware RMS', f'{deg:.2f} deg', '<= 0.5 deg', deg <= 0.5)


def print_table(result: dict[str, Any]) -> None:
    """Baseline, then each run."""
    b = result['baseline']
    print('## bench/stack_cpu.py\n')
    print(f'baseline, raw cyclonedds-python JointState pair at 50 Hz: writer '
          f'{b["writer_percent"]:.1f} %, reader {b["reader_percent"]:.1f} %, pair '
          f'{b["pair_percent"]:.1f} % of a core ({b["received"]} of {b["sent"]} received); '
          f'{result["nproc"]} cores')
    for run in result['runs']:
        print_run(run, b['pair_percent'])
