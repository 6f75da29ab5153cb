"""Dynamics models, control laws and the controller node."""
