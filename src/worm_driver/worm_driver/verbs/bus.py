"""
``worm bus``: scan, read, move, set-id, calibrate-home, monitor and emulate an LX-16A bus.

Every subcommand but ``emulate`` opens ``--port`` (default ``/dev/ttyUSB0``) at ``--baud``.
``emulate`` serves a virtual bus on a pty linked at ``--link`` and prints the path when ready;
SIGUSR1 unplugs it and SIGUSR2 plugs it back in; SIGINT or SIGTERM stop it.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from typing import Any, Callable

import yaml  # type: ignore[import-untyped, unused-ignore]  # no types-PyYAML here

from worm_driver.errors import BusError, EmulatorError, MappingError, PortError
from worm_driver.mapping import JointMap, JointMapping
from worm_driver.readout import describe
from worm_driver.registers import read_registers
from worm_driver.scan import scan, SCAN_RETRIES, SCAN_TIMEOUT, ScanResult
from worm_driver.servo import Servo, set_id
from worm_driver.transport import Bus, BusSettings, EchoMode


__all__ = ['parse_ids', 'register', 'scan_lines']


def parse_ids(text: str) -> tuple[int, ...]:
    """IDs from ``1,2,5`` or ``0-253`` (or a mix); EmulatorError names a bad item."""
    ids: list[int] = []
    for item in filter(None, (s.strip() for s in text.split(','))):
        lo, sep, hi = item.partition('-')
        try:
            ids += list(range(int(lo), int(hi) + 1)) if sep else [int(item)]
        except ValueError:
            raise EmulatorError(f'servo IDs {text!r}: {item!r} is not an ID or a range') from None
    bad = [i for i in ids if not 0 <= i <= 253]
    if bad or not ids:
        raise EmulatorError(f'servo IDs {text!r}: need IDs in 0..253, got {bad or "none"}')
    return tuple(ids)


def _open(args: argparse.Namespace) -> Bus:
    import serial

    try:
        port = serial.Serial(args.port, args.baud, timeout=args.timeout)
    except (serial.SerialException, OSError, ValueError) as err:
        raise PortError(f'cannot open {args.port}: {err}') from err
    return Bus(port, BusSettings(args.timeout, args.retries, EchoMode(args.echo)))


def _with_bus(run: Callable[[Bus, argparse.Namespace], int]) -> Callable[[argparse.Namespace],
                                                                         int]:
    def func(args: argparse.Namespace) -> int:
        bus = _open(args)
        try:
            return run(bus, args)
        finally:
            bus.close()
    return func


def scan_lines(result: ScanResult, asked: int) -> list[str]:
    """``worm bus scan``'s output: one line per ID found or flagged, then the summary."""
    lines = []
    for sid in sorted(set(result.present) | set(result.garbled)):
        note = ''
        if sid in result.duplicates:
            note = '  DUPLICATE: two valid replies to one request, more than one servo has this ID'
        elif sid in result.garbled:
            note = ('  NO VALID REPLY: bad replies on every attempt (two servos on this ID, or a '
                    'bad line)')
        lines.append(f'{sid}{note}')
    lines.append(f'{len(result.present)} servo(s) answered of {asked} ID(s) asked; '
                 f'{len(result.recovered)} needed retries (of {len(result.retried)} asked '
                 f'again), {len(result.duplicates)} duplicate(s), {len(result.garbled)} '
                 'without a valid reply')
    return lines


def _scan(bus: Bus, args: argparse.Namespace) -> int:
    result = scan(bus, args.ids, timeout=args.timeout, retries=args.retries)
    *ids, summary = scan_lines(result, len(set(args.ids)))
    for line in ids:
        print(line)
    print(summary, file=sys.stderr)
    if not result.present:
        print('no servo answered', file=sys.stderr)
    return 0 if result.present and not result.flagged else 1


def _joint(servo_id: int) -> JointMap | None:
    try:
        return JointMapping.from_robot().by_id(servo_id)
    except MappingError:
        return None


def _read(bus: Bus, args: argparse.Namespace) -> int:
    rows: dict[int, dict[str, Any]] = {
        sid: read_registers(Servo(bus, sid)).as_dict() for sid in args.ids}
    complete = not any(regs['errors'] for regs in rows.values())
    if args.json:
        print(json.dumps({str(k): v for k, v in rows.items()}, indent=2))
    else:
        for sid, regs in rows.items():
            errors = regs.pop('errors')
            joint = _joint(sid)
            print(f'servo {sid}:' + (f' ({joint.name})' if joint else ''))
            for key, value in regs.items():
                text = describe(key, value, joint) if key not in errors else \
                    'error: ' + errors[key]
                print(f'  {key:18} {text}')
    return 0 if complete else 1


def _move(bus: Bus, args: argparse.Namespace) -> int:
    units = args.position
    if args.radians:
        units = JointMapping.from_robot().by_id(args.id).to_units(float(args.position))
    servo = Servo(bus, args.id)
    try:
        start = servo.position()  # an absent servo must not be reported as moving
    except PortError:
        raise
    except BusError as err:
        print(f'worm bus move: error: servo {args.id} did not answer on {args.port}, not moved '
              f'({err})', file=sys.stderr)
        return 1
    servo.move(int(units), args.time_ms)
    try:
        taken = servo.read_move()
    except PortError:
        raise
    except BusError as err:
        print(f'worm bus move: error: servo {args.id} answered, then not when asked whether it '
              f'took the move ({err})', file=sys.stderr)
        return 1
    if taken != (int(units), args.time_ms):
        print(f'worm bus move: error: servo {args.id} reports move {taken}, not the '
              f'{(int(units), args.time_ms)} sent', file=sys.stderr)
        return 1
    print(f'servo {args.id}: moving from {start} to {int(units)} units over {args.time_ms} ms')
    return 0


def _set_id(bus: Bus, args: argparse.Namespace) -> int:
    old = set_id(bus, args.new_id)
    print(f'servo {old} is now servo {args.new_id}')
    return 0


def _calibrate_home(bus: Bus, args: argparse.Namespace) -> int:
    homes = [Servo(bus, sid).position() for sid in args.ids]
    text = yaml.safe_dump({'bus': {'ros__parameters': {'ids': list(args.ids), 'homes': homes}}},
                          default_flow_style=None, sort_keys=False)
    if args.output:
        with open(args.output, 'w', encoding='utf-8') as f:
            f.write(text)
        print(f'homes {homes} written to {args.output}')
    else:
        sys.stdout.write(text)
    return 0


def _monitor(bus: Bus, args: argparse.Namespace) -> int:
    n = 0
    clear = sys.stdout.isatty()
    while args.count <= 0 or n < args.count:
        lines = [f'{"id":>3} {"pos":>5} {"temp":>5} {"volt":>6} {"load":>5}  error']
        for sid in args.ids:
            s = Servo(bus, sid)
            try:
                lines.append(f'{sid:>3} {s.position():>5} {s.temperature():>4}C '
                             f'{s.voltage() / 1000:>5.2f}V {str(s.is_loaded()):>5}')
            except BusError as err:
                lines.append(f'{sid:>3} {"-":>5} {"-":>5} {"-":>6} {"-":>5}  {err}')
        print(('\x1b[H\x1b[2J' if clear else '') + '\n'.join(lines), flush=True)
        n += 1
        if args.count <= 0 or n < args.count:
            time.sleep(args.period)
    return 0


def _emulate(args: argparse.Namespace) -> int:
    from worm_driver.virtual import parse_faults, VirtualBus
    from worm_driver.virtual.server import install_signal_handlers

    stop = threading.Event()
    try:
        vbus = VirtualBus(args.link, args.ids, echo=args.echo, wire_timing=args.wire_timing,
                          faults=parse_faults(args.fault or ''), reply_latency=args.latency,
                          baud=args.baud, poll=args.poll)
    except EmulatorError as err:  # a usage error: one line, exit 2 (as argparse's own)
        print(f'{args.error_prefix}: error: {err}', file=sys.stderr)
        return 2
    try:
        vbus.start()
    except EmulatorError as err:
        vbus.stop()  # closes what the bus opened
        print(f'{args.error_prefix}: error: {err}', file=sys.stderr)
        return 2
    try:
        install_signal_handlers(vbus)
        # SIGINT and SIGTERM only set the stop: a second Ctrl-C (terminal and launcher both
        # send one) must not interrupt closing the pty.
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: stop.set())
        print(vbus.link, flush=True)
        while not stop.wait(0.2):
            pass
    finally:
        vbus.stop()
    return 0


def _port_args(p: argparse.ArgumentParser, timeout: float, retries: int) -> None:
    p.add_argument('--port', default='/dev/ttyUSB0', help='serial port (default /dev/ttyUSB0)')
    p.add_argument('--baud', type=int, default=115200, help='baud rate (default 115200)')
    p.add_argument('--timeout', type=float, default=timeout,
                   help=f'reply timeout [s] (default {timeout:g})')
    p.add_argument('--retries', type=int, default=retries,
                   help=f'extra attempts per read (default {retries})')
    p.add_argument('--echo', choices=[e.value for e in EchoMode], default='auto',
                   help='echo handling of the adapter (default auto)')


def _ids_arg(p: argparse.ArgumentParser, default: str) -> None:
    p.add_argument('--ids', type=parse_ids, default=parse_ids(default),
                   help=f'servo IDs, e.g. 1,2,3 or 1-5 (default {default})')


def _port_command(sub: argparse._SubParsersAction, name: str, help_text: str,  # type: ignore[type-arg]
                  run: Callable[[Bus, argparse.Namespace], int], ids: str | None = None,
                  timeout: float = 0.05, retries: int = 2) -> argparse.ArgumentParser:
    p: argparse.ArgumentParser = sub.add_parser(name, help=help_text, description=help_text)
    _port_args(p, timeout, retries)
    if ids is not None:
        _ids_arg(p, ids)
    p.set_defaults(func=_with_bus(run))
    return p


def _add_emulate(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('emulate', help='serve a virtual LX-16A bus on a pty',
                       description='Serve a virtual LX-16A bus on a pty linked at --link; prints '
                                   'the path when ready. SIGUSR1 unplugs, SIGUSR2 replugs.')
    p.add_argument('--link', required=True, help='path of the symlink to the pty')
    p.add_argument('--baud', type=int, default=115200, help='baud of the wire timing')
    _ids_arg(p, '1,2,3,4,5')
    p.add_argument('--echo', action='store_true', help='echo the host bytes (one-wire adapter)')
    p.add_argument('--wire-timing', action='store_true', help='byte time and reply latency')
    p.add_argument('--latency', type=float, default=0.0001, help='reply latency [s]')
    p.add_argument('--poll', type=float, default=0.0, metavar='S',
                   help='poll for the next request S s after each reply instead of sleeping: '
                        'exact request times, at a CPU cost (default 0)')
    p.add_argument('--fault', help='faults, e.g. drop=0.1,missing=3 (see docs/driver.md)')
    p.set_defaults(func=_emulate, error_prefix='worm bus emulate')


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``worm bus`` and its subcommands."""
    bus = subparsers.add_parser(
        'bus', help='LX-16A bus tools',
        description='Scan, read, move, renumber, calibrate, monitor or emulate an LX-16A bus.')
    sub = bus.add_subparsers(dest='bus_command', metavar='SUBCOMMAND', required=True)
    _port_command(sub, 'scan', 'list the IDs that answer, flag duplicates', _scan, '0-253',
                  SCAN_TIMEOUT, SCAN_RETRIES)
    p = _port_command(sub, 'read', 'every register of every servo', _read, '1-5')
    p.add_argument('--json', action='store_true', help='print JSON')
    p = _port_command(sub, 'move', 'move one servo', _move)
    p.add_argument('id', type=int)
    p.add_argument('position', type=float, help='units 0..1000 (or radians with --radians)')
    p.add_argument('--time-ms', type=int, default=1000)
    p.add_argument('--radians', action='store_true', help='position is a joint angle [rad]')
    p = _port_command(sub, 'set-id', 'renumber the only servo on the bus', _set_id)
    p.add_argument('new_id', type=int)
    p = _port_command(sub, 'calibrate-home', 'write the current positions as the node homes',
                      _calibrate_home, '1-5')
    p.add_argument('--output', '-o', help='params YAML to write (default: stdout)')
    p = _port_command(sub, 'monitor', 'live table of positions, temperatures, voltages',
                      _monitor, '1-5')
    p.add_argument('--count', type=int, default=0, help='stop after N refreshes (0: never)')
    p.add_argument('--period', type=float, default=0.5, help='seconds between refreshes')
    _add_emulate(sub)
