"""Console scripts of worm_driver: the start-up signal guard first (worm_common.startup)."""

from worm_common.startup import guarded


__all__ = ['bus', 'virtual_bus']

bus = guarded('worm_driver.bus_node:main')
virtual_bus = guarded('worm_driver.virtual.cli:main')
