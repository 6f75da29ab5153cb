"""LX-16A bus servo driver: protocol, transport, virtual bus, bus-node core and bus node."""
