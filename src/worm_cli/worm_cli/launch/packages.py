"""
Where a package's share directory and prefix are, with or without a ROS workspace.

The lookup order: the ament index of every prefix in ``AMENT_PREFIX_PATH`` (a colcon or ROS
install), then ``sys.prefix/share/<pkg>`` (where pip installs ``data_files``), then the
source tree (``src/<pkg>``, found from the package's module or beside worm_common's own
source), which is what an editable install leaves.
"""

from __future__ import annotations

from collections.abc import Mapping
import importlib.util
import os
from pathlib import Path
import sys

from worm_cli.errors import LaunchError


__all__ = ['ament_prefixes', 'find_package_share', 'find_package_prefix', 'source_tree']

_MARKER = Path('share', 'ament_index', 'resource_index', 'packages')


def ament_prefixes(package: str, environ: Mapping[str, str] | None = None) -> list[Path]:
    """Prefixes of ``AMENT_PREFIX_PATH`` whose ament index lists ``package``, in order."""
    env = os.environ if environ is None else environ
    prefixes = [Path(p) for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    return [p for p in prefixes if (p / _MARKER / package).is_file()]


def source_tree(package: str) -> Path | None:
    """The source directory ``src/<package>`` of an editable or checked-out workspace."""
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    candidates = []
    if spec is not None and spec.origin:
        candidates.append(Path(spec.origin).resolve().parent.parent)
    candidates.append(Path(__file__).resolve().parents[3] / package)
    for root in candidates:
        if root.name == package and ((root / 'package.xml').is_file()
                                     or (root / 'setup.py').is_file()):
            return root
    return None


def find_package_share(package: str, environ: Mapping[str, str] | None = None) -> Path:
    """Share directory of ``package``; raise LaunchError if it cannot be found."""
    prefixes = ament_prefixes(package, environ)
    if prefixes:
        return prefixes[0] / 'share' / package
    installed = Path(sys.prefix) / 'share' / package
    if installed.is_dir():
        return installed
    tree = source_tree(package)
    if tree is not None:
        return tree
    raise LaunchError(f"package '{package}' not found")


def find_package_prefix(package: str, environ: Mapping[str, str] | None = None) -> Path:
    """Install prefix of ``package`` (``sys.prefix`` when it is a pip install)."""
    prefixes = ament_prefixes(package, environ)
    if prefixes:
        return prefixes[0]
    if (Path(sys.prefix) / 'share' / package).is_dir() or source_tree(package) is not None:
        return Path(sys.prefix)
    raise LaunchError(f"package '{package}' not found")
