"""LX-16A bus servo driver: protocol, bus, virtual bus and the bus node."""
