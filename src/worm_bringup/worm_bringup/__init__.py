"""Bring-up of the worm robot: scenario launch files, the RViz view and the main job."""
