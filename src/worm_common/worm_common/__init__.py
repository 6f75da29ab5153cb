"""Shared by every worm package: node runtime, message classes, robot parameters, CLI."""
