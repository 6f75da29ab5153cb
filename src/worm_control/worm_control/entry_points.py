"""Console scripts of worm_control: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['controller']

controller = guarded('worm_control.controller_node:main')
