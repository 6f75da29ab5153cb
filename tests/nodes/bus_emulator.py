"""
Test helper: the virtual LX-16A bus in this process, controlled on stdin.

``bus_emulator.py LINK CONTROL`` makes a FIFO at CONTROL and prints the link path when ready.
Lines written to the FIFO: ``supply ID MV`` sets a servo's supply voltage [mV]; ``state`` prints
one JSON line ``{"state": {id: {...}}}`` with each servo's load, position, alarm, temperature and
voltage. SIGUSR1 unplugs, SIGUSR2 replugs, SIGINT/SIGTERM stop it.
"""

import json
import os
import signal
import sys
import threading

from worm_driver.virtual import VirtualBus
from worm_driver.virtual.server import install_signal_handlers


def _state(vbus: VirtualBus) -> dict:
    with vbus.lock:
        return {s.id: {'loaded': s.loaded, 'position': s.position, 'alarm': s.alarm,
                       'temperature': s.temperature, 'voltage_mv': s.voltage_mv}
                for s in vbus.servos}


def _serve_control(vbus: VirtualBus, control: str) -> None:
    while True:
        with open(control, encoding='utf-8') as fifo:
            for line in fifo:
                words = line.split()
                if words[:1] == ['supply']:
                    with vbus.lock:
                        vbus.servo(int(words[1])).supply_mv = int(words[2])
                    print(f'supply {words[1]} {words[2]}', flush=True)
                elif words[:1] == ['state']:
                    print(json.dumps({'state': _state(vbus)}), flush=True)


def main() -> None:
    link, control = sys.argv[1:3]
    os.mkfifo(control)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    with VirtualBus(link) as vbus:
        install_signal_handlers(vbus)
        threading.Thread(target=_serve_control, args=(vbus, control), daemon=True).start()
        print(vbus.link, flush=True)
        while not stop.wait(0.2):
            pass
    print('stopped', flush=True)


if __name__ == '__main__':
    main()
