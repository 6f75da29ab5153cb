"""A Foxglove WebSocket view of the robot and its twin, for Foxglove or Lichtblick, without ROS."""
