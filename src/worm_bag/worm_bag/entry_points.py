"""Console scripts of worm_bag: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['record']

record = guarded('worm_bag.record_main:main')
