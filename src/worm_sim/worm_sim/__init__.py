"""PyBullet digital twin: URDF, world, range sensor and the twin node."""
