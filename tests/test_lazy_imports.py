"""Every ``worm`` verb answers without loading what only its work needs (first output < 1 s)."""

from __future__ import annotations

import json
import subprocess
import sys


#: Heavy modules no verb may import before it runs: their import alone costs 0.3-1 s.
HEAVY = ('pybullet', 'matplotlib', 'scipy', 'cyclonedds')

_PROBE = '''
import contextlib, io, json, sys
from worm_cli.cli import build_parser
parser = build_parser()
verbs = sorted(parser._subparsers._group_actions[0].choices)
for verb in verbs:
    with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):
        parser.parse_args([verb, '--help'])
from worm_dds import typestore as store
print(json.dumps({'verbs': verbs, 'modules': sorted(sys.modules),
                  'typestore_built': store.typestore.cache_info().currsize > 0}))
'''


def test_parsing_every_verb_loads_no_heavy_module_and_builds_no_type_store() -> None:
    out = subprocess.run([sys.executable, '-c', _PROBE], capture_output=True, text=True,
                         timeout=120, check=True)
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert {'bag', 'bus', 'demo', 'gait', 'sim', 'topic'} <= set(found['verbs'])
    loaded = [m for m in found['modules'] if m.split('.')[0] in HEAVY]
    assert not loaded, f'imported by the verb parsers: {loaded[:10]}'
    assert not found['typestore_built']
