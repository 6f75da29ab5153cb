"""
Cyclone DDS configuration of a process, built from the environment as rmw_cyclonedds does.

``ROS_DOMAIN_ID`` picks the domain; ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (SUBNET when unset,
LOCALHOST, OFF, SYSTEM_DEFAULT) and ``ROS_STATIC_PEERS`` become an XML fragment placed before
OFF, SYSTEM_DEFAULT) and ``ROS_STATIC_PEERS`` become an XML fragment placed before
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import logging
import os

from worm_dds.errors import RuntimeBackendError


__all__ = ['DiscoveryOptions', 'cyclone_config', 'discovery_options', 'domain_id_from_env']

_log = logging.getLogger('worm_dds')
_RANGES = ('SUBNET', 'LOCALHOST', 'OFF', 'SYSTEM_DEFAULT')


@dataclass(frozen=True)
class DiscoveryOptions:
    """rmw_discovery_options_t: the automatic discovery range and static peers."""

    automatic_discovery_range: str = 'SUBNET'
    static_peers: tuple[str, ...] = ()


def domain_id_from_env(env: Mapping[str, str] | None = None) -> int:
    """``ROS_DOMAIN_ID`` (default 0); a non-integer or out-of-range value is an error."""
    env = os.environ if env is None else env
    text = env.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        raise RuntimeBackendError(f'ROS_DOMAIN_ID {text!r} is not an integer') from None
    if not 0 <= value <= 232:
        raise RuntimeBackendError(f'ROS_DOMAIN_ID {value} is outside 0..232')
    return value


def discovery_options(env: Mapping[str, str] | None = None) -> DiscoveryOptions:
    """The discovery options rcl reads from the environment."""
    env = os.environ if env is None else env
    text = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '')
    if not text:
        rng = 'LOCALHOST' if env.get('ROS_LOCALHOST_ONLY', '') == '1' else 'SUBNET'
    elif text in _RANGES:
        rng = text
    else:
        _log.warning("Invalid value '%s' specified for 'ROS_AUTOMATIC_DISCOVERY_RANGE', "
                     'assuming localhost only', text)
        rng = 'LOCALHOST'
    peers = tuple(p.strip() for p in env.get('ROS_STATIC_PEERS', '').split(';') if p.strip())
    return DiscoveryOptions(rng, peers)


def cyclone_config(options: DiscoveryOptions, env: Mapping[str, str] | None = None) -> str:
    """The configuration string rmw_cyclonedds passes to ``dds_create_domain``."""
    env = os.environ if env is None else env
    rng = options.automatic_discovery_range
    localhost_peer = rng == 'LOCALHOST'
    static_peers = rng in ('SUBNET', 'LOCALHOST')
    no_multicast = rng in ('LOCALHOST', 'OFF')
    if options.static_peers and not static_peers:
        _log.warning('%d static peers were specified, but discovery is %s, so these static '
                     'peers will be ignored.', len(options.static_peers), rng)
    config = ''
    if localhost_peer or static_peers or no_multicast:
        config = '<CycloneDDS><Domain>'
        if no_multicast:
            # Beyond rmw: with multicast off and only a localhost peer, Cyclone DDS 11 (the
            # PyPI wheel) on the default interface is not discovered by rmw_cyclonedds'
            # 0.10 (checked on Jazzy); on the loopback interface it is. Interfaces that the
            # user configures in CYCLONEDDS_URI win (Cyclone refuses one listed twice).
            own = 'NetworkInterface' in env.get('CYCLONEDDS_URI', '')
            loopback = ('<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
                        if localhost_peer and not own else '')
            config += f'<General>{loopback}<AllowMulticast>false</AllowMulticast></General>'
        if no_multicast and not localhost_peer and not static_peers:
            config += ('<Discovery><ParticipantIndex>none</ParticipantIndex>'
                       f'<Tag>ros_discovery_off_{os.getpid()}</Tag>')
        else:
            config += ('<Discovery><ParticipantIndex>auto</ParticipantIndex>'
                       '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>')
        peers = (['localhost'] if localhost_peer else []) + (
            list(options.static_peers) if static_peers else [])
        if peers:
            config += '<Peers>' + ''.join(f'<Peer address="{p}"/>' for p in peers) + '</Peers>'
        config += '</Discovery></Domain></CycloneDDS>,'
    return config + env.get('CYCLONEDDS_URI', '')
