"""
The assets a client may fetch (Foxglove's ``fetchAsset``): the robot's URDF, by ``package://`` URI.

Only the URIs in the store are served, each from bytes held in memory: no path of a request ever
reaches the file system, so ``package://worm_sim/../../etc/passwd`` is simply unknown. The URDF
is the one worm_sim installs (``share/worm_sim/urdf/worm.urdf``), else the checked-in
``src/worm_sim/urdf/worm.urdf``, else the text :func:`worm_sim.urdf.robot_urdf` generates (the
same, from the same robot parameters). It has no meshes: its links are boxes.
"""

from __future__ import annotations

from collections.abc import Mapping


__all__ = ['URDF_URI', 'AssetStore', 'robot_assets']

URDF_URI = 'package://worm_sim/urdf/worm.urdf'


class AssetStore:
    """Bytes by URI; :meth:`get` is the server's asset handler (None: not found)."""

    def __init__(self, assets: Mapping[str, bytes]) -> None:
        self._assets = dict(assets)

    @property
    def uris(self) -> tuple[str, ...]:
        """The URIs served."""
        return tuple(self._assets)

    def get(self, uri: str) -> bytes | None:
        """The asset at ``uri``, or None."""
        return self._assets.get(uri)


def robot_assets() -> AssetStore:
    """The robot's URDF under :data:`URDF_URI`."""
    from worm_sim.urdf import installed_urdf_path, robot_urdf, source_urdf_path
    for path in (installed_urdf_path(), source_urdf_path()):
        if path is not None and path.is_file():
            return AssetStore({URDF_URI: path.read_bytes()})
    return AssetStore({URDF_URI: robot_urdf().encode('utf-8')})
