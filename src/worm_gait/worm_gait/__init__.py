"""Kinematics, inverse kinematics, metachronal gaits, trajectories and the planner node."""
