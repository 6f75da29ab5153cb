"""Console scripts of worm_view: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['view']

view = guarded('worm_view.view_node:main')
