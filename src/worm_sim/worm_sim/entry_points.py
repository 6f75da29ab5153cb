"""Console scripts of worm_sim: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['twin']

twin = guarded('worm_sim.twin_node:main')
