"""
The Fast DDS discovery profile our processes bring under rclpy, unless the user has their own.

Fast DDS (Jazzy's default RMW) announces a new participant 5 times, 0.1 s apart, then every 3 s.
A process that starts after that first half second learns of the participants already running
only at their next announcement: ``worm demo``'s eight processes start over about 2 s on two
cores, and each pair that missed the other's burst waited up to 3 s more (bench/stack_cpu.py:
the recorder saw the nodes' publishers ~3 s after the nodes were up). The profile announces a
new participant every 0.1 s for its first 5 s and every 1 s after, so processes that start
together find each other at once, and a tool started later within about 1 s. Nothing else of
Fast DDS's defaults changes, and participants with or without the profile interoperate
(announcements only decide when they meet).

It applies when the RMW is Fast DDS (``RMW_IMPLEMENTATION`` unset or rmw_fastrtps_*) and no
profile file is named (``FASTRTPS_DEFAULT_PROFILES_FILE`` or ``FASTDDS_DEFAULT_PROFILES_FILE``);
``WORM_FASTDDS_PROFILE=0`` leaves Fast DDS at its own defaults. ``ros.init`` applies it, before
rclpy creates the participant.
"""

from __future__ import annotations

from collections.abc import MutableMapping
from pathlib import Path


__all__ = ['PROFILE', 'describe', 'discovery_profile', 'use_discovery_profile']

#: The profile file, shipped with the package (its comment and the tests give its values).
PROFILE = Path(__file__).with_name('fastdds_discovery.xml')

#: The variables that name a profile file: Fast DDS reads either.
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


def _left_out(env: MutableMapping[str, str]) -> str | None:
    """Why no profile of ours applies under ``env`` at all (not Fast DDS, turned off), or None."""
    rmw = env.get('RMW_IMPLEMENTATION', '').strip()
    if rmw and not rmw.startswith('rmw_fastrtps'):
        return f'none of ours ({rmw} is not Fast DDS)'
    if env.get('WORM_FASTDDS_PROFILE', '1').strip() == '0':
        return "Fast DDS's defaults (WORM_FASTDDS_PROFILE=0)"
    return None


def _named(env: MutableMapping[str, str]) -> tuple[str, str] | None:
    """The (variable, file) that names a profile file in ``env``, or None."""
    for name in PROFILE_VARIABLES:
        named = env.get(name, '').strip()
        if named:
            return name, named
    return None


def discovery_profile(env: MutableMapping[str, str]) -> Path | None:
    """The profile to name in ``env`` for this process, or None (not Fast DDS, or the user's)."""
    if _left_out(env) is not None or _named(env) is not None:
        return None
    return PROFILE


def use_discovery_profile(env: MutableMapping[str, str]) -> Path | None:
    """Name our profile in ``env`` (``os.environ``: before rclpy.init) where it applies."""
    profile = discovery_profile(env)
    if profile is not None:
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(profile)
    return profile


def describe(env: MutableMapping[str, str]) -> str:
    """What a process started with ``env`` gives Fast DDS as its profile, in words."""
    left_out = _left_out(env)
    if left_out is not None:
        return left_out
    named = _named(env)
    if named is not None:
        name, path = named
        whose = "worm_common's discovery profile" if path == str(PROFILE) else 'yours'
        return f'{path} ({whose}, from {name})'
    return f"{PROFILE} (worm_common's discovery profile)"
