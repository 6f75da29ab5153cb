"""Console scripts of worm_cli: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['run', 'worm']

#: ``worm``: every verb.
worm = guarded('worm_cli.cli:main')
#: ``worm run`` alone, without loading the other verbs (the launcher's per-node runner).
run = guarded('worm_cli.verbs.run:main')
