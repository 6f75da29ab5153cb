"""The packages install with plain pip; data files travel in their wheels."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys
import zipfile


ROOT = Path(__file__).resolve().parent.parent


def wheel_contents(package: str, folder: Path) -> list[str]:
    """The file names in a wheel of ``src/<package>`` built into ``folder``."""
    result = subprocess.run(
        [sys.executable, '-m', 'pip', 'wheel', '--no-deps', '-q',
         '-w', str(folder), str(ROOT / 'src' / package)],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return zipfile.ZipFile(next(folder.glob(f'{package}-*.whl'))).namelist()


def test_worm_dds_wheel_carries_the_worm_msgs_definitions(tmp_path: Path) -> None:
    names = wheel_contents('worm_dds', tmp_path)
    msgs = sorted(Path(n).name for n in names if n.startswith('worm_dds/interfaces/'))
    expected = sorted(p.name for kind in ('msg', 'action')
                      for p in (ROOT / 'src' / 'worm_msgs' / kind).glob(f'*.{kind}'))
    assert msgs == expected


def test_worm_common_wheel_carries_its_fast_dds_profile(tmp_path: Path) -> None:
    assert 'worm_common/fastdds_discovery.xml' in wheel_contents('worm_common', tmp_path)


def test_every_python_package_declares_its_ament_index_marker() -> None:
    for setup in sorted((ROOT / 'src').glob('*/setup.py')):
        pkg = setup.parent.name
        text = setup.read_text()
        assert (setup.parent / 'resource' / pkg).is_file(), pkg
        assert "'resource/' + package_name" in text, pkg
        assert (setup.parent / 'setup.cfg').read_text().count(f'$base/lib/{pkg}') == 2, pkg
        assert f'<name>{pkg}</name>' in (setup.parent / 'package.xml').read_text(), pkg
