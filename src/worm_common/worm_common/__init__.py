"""
worm_common: the node kit every worm node imports, and nothing else.

``ros`` (rclpy, or the built-in runtime where rclpy is missing), ``messages``, ``parameters``,
``diagnostics``, ``refusals``, ``stamps``, ``node_main`` and ``startup``. Importing it has no
side effect: the start-up signal guard runs from each executable's entry point.
"""
