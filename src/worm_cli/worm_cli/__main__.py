"""``python -m worm_cli [VERB ...]``: the ``worm`` command; ``run`` loads no other verb."""

import sys

from worm_cli.entry_points import run, worm


if __name__ == '__main__':
    if sys.argv[1:2] == ['run']:
        del sys.argv[1]
        sys.exit(run())
    sys.exit(worm())
