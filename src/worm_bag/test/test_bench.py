import json
from pathlib import Path
import subprocess
import sys

import pytest


BENCH = Path(__file__).resolve().parents[3] / 'bench' / 'record_soak.py'


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
@pytest.mark.skipif(not BENCH.is_file(), reason=f'{BENCH} is not in this checkout '
                    '(the benches live at the repository root)')
def test_record_soak_loses_no_message_in_a_short_run(storage):
    proc = subprocess.run([sys.executable, str(BENCH), '--minutes', '0.03', '--storage', storage],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result['sent'] >= 5 * 150 and result['lost'] == 0 and result['duplicated'] == 0
    assert result['in_bag'] == result['sent']
