"""The worm robot's description: its parameters, the shared errors and diagnostic levels.

Pure Python over numpy: no ROS, no DDS. The cores (gait, control, sim, driver) import it; the
runtime (worm_common) and the nodes build on it.
"""
