"""The ``worm bag`` verb."""
