"""Node-kit tests make nodes in-process: their DDS traffic stays on loopback, in its own domain."""

from __future__ import annotations

import os


os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['CYCLONEDDS_URI'] = (
    '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
    f'</General><Discovery><Tag>worm-unit-{os.getpid()}</Tag></Discovery></Domain></CycloneDDS>')
