"""``worm bag record``'s checks before it records."""

import argparse

import pytest

from worm_bag.errors import BagWriteError
from worm_bag.verbs import bag as bag_verb


def _cli(argv):
    parser = argparse.ArgumentParser()
    bag_verb.register(parser.add_subparsers())
    args = parser.parse_args(argv)
    return args.func(args)


def test_record_refuses_an_existing_directory_before_any_dds_setup(tmp_path, monkeypatch):
    made = []
    monkeypatch.setattr(bag_verb, 'find_source_factory', lambda: made.append)
    (tmp_path / 'bag').mkdir()
    with pytest.raises(BagWriteError, match=r'cannot create bag .*bag'):
        _cli(['bag', 'record', '-o', str(tmp_path / 'bag'), '/worm/joint_states'])
    assert made == []  # the source (the DDS participant) was never made
