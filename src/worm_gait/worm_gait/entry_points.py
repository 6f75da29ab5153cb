"""Console scripts of worm_gait: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['planner']

planner = guarded('worm_gait.planner_node:main')
