"""The one module of private cyclonedds calls checks the version and the calls it needs."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import pytest

from worm_dds import private
from worm_dds.errors import RuntimeBackendError


def _calls() -> SimpleNamespace:
    return SimpleNamespace(ddspy_write=lambda ref, data: 0, ddspy_take=lambda ref, m, n: [])


def test_the_installed_cyclonedds_passes_the_check() -> None:
    version = private.installed_version()
    assert version is not None
    private.check(version, private._clayer)


@pytest.mark.parametrize('version', ['11.0.1', '11.0.1.post1', '11.9.3'])
def test_versions_in_the_tested_range_pass(version: str) -> None:
    private.check(version, _calls())


@pytest.mark.parametrize('version', ['11.0.0', '10.5.2', '12.0.0', '12', 'dev'])
def test_versions_outside_the_tested_range_are_refused_with_the_range(version: str) -> None:
    with pytest.raises(RuntimeBackendError) as err:
        private.check(version, _calls())
    assert f'the installed cyclonedds is {version}' in str(err.value)
    assert '>= 11.0.1, < 12' in str(err.value)


def test_no_package_metadata_is_refused() -> None:
    with pytest.raises(RuntimeBackendError, match='unknown'):
        private.check(None, _calls())


def test_a_c_layer_without_the_calls_is_refused_naming_them() -> None:
    with pytest.raises(RuntimeBackendError, match=r'_clayer\.ddspy_take\b'):
        private.check('11.0.1', SimpleNamespace(ddspy_write=lambda ref, data: 0))
    with pytest.raises(RuntimeBackendError, match='ddspy_write, ddspy_take'):
        private.check('11.0.1', None)


def test_the_version_lookup_feeds_the_check(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(private.metadata, 'version', lambda name: '12.1.0')
    assert private.installed_version() == '12.1.0'

    def missing(name: str) -> str:
        raise private.metadata.PackageNotFoundError(name)
    monkeypatch.setattr(private.metadata, 'version', missing)
    assert private.installed_version() is None


def test_an_entity_without_its_handle_is_refused() -> None:
    with pytest.raises(RuntimeBackendError, match='SimpleNamespace has no integer _ref'):
        private.RawWriter(SimpleNamespace())
    with pytest.raises(RuntimeBackendError, match='_ref'):
        private.RawReader(SimpleNamespace(_ref=None))
    assert private.RawReader(SimpleNamespace(_ref=7))._ref == 7


_PROBE = '''
import importlib.metadata as md
real = md.version
md.version = lambda name: '12.0.0' if name == 'cyclonedds' else real(name)
from worm_dds.errors import RuntimeBackendError
try:
    import worm_dds.entities
except RuntimeBackendError as err:
    print('refused:', err)
'''


def test_importing_the_backend_with_an_untested_version_fails_at_import() -> None:
    out = subprocess.run([sys.executable, '-c', _PROBE], capture_output=True, text=True,
                         timeout=60, check=True)
    assert 'refused: the DDS backend uses private calls of cyclonedds' in out.stdout
    assert 'the installed cyclonedds is 12.0.0' in out.stdout
