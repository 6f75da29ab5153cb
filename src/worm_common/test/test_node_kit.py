"""The node-glue kit: parameter tables, /diagnostics from health rules, stamps."""

from __future__ import annotations

from dataclasses import dataclass
import enum
from typing import Iterator

import pytest

from worm_common import ros
from worm_common.diagnostics import diagnostic_array
from worm_common.errors import StartRefusedError
from worm_common.parameters import declare, on_change, ParameterSpec, plain, ros_value, specs_for
from worm_common.stamps import stamp_header, stamp_ns, stamp_seconds
from worm_description.errors import ParameterError
from worm_description.health import Health, Level


class Mode(enum.Enum):
    FAST = 'fast'
    SLOW = 'slow'


@dataclass(frozen=True)
class Config:
    rate: float = 50.0
    mode: Mode = Mode.FAST
    ids: tuple[int, ...] = (1, 2)

    def __post_init__(self) -> None:
        if not 0 < self.rate <= 100:
            raise ParameterError(f'rate {self.rate} Hz must be in (0, 100]')


DESCRIPTIONS = {'rate': 'rate [Hz]', 'mode': 'fast or slow', 'ids': 'servo IDs'}


def build(values: dict) -> Config:
    return Config(values['rate'], Mode(values['mode']), values['ids'])


@pytest.fixture
def node(request: pytest.FixtureRequest) -> Iterator:
    args = getattr(request, 'param', [])
    ros.init(args=['prog', *args])
    made = ros.Node('kit_probe')
    yield made
    made.destroy_node()
    ros.try_shutdown()


def test_table_over_a_dataclass_restates_no_default() -> None:
    specs = specs_for(Config(), DESCRIPTIONS, read_only=('ids',), ranges={'rate': (0.1, 100)})
    assert [(s.name, s.default, s.read_only) for s in specs] == [
        ('rate', 50.0, False), ('mode', 'fast', False), ('ids', [1, 2], True)]
    assert specs[0].range == (0.1, 100)


def test_table_refuses_unknown_and_undescribed_names() -> None:
    with pytest.raises(ValueError, match=r"unknown \['rat'\]"):
        specs_for(Config(), DESCRIPTIONS, read_only=('rat',))
    with pytest.raises(ValueError, match=r"undescribed \['ids'\]"):
        specs_for(Config(), {'rate': 'r', 'mode': 'm'})


def test_values_convert_both_ways() -> None:
    assert ros_value((Mode.SLOW, 2)) == ['slow', 2]
    assert plain([1.0, 2.0]) == (1.0, 2.0) and plain('x') == 'x'


@pytest.mark.parametrize('node', [['--ros-args', '-p', 'rate:=20.0']], indirect=True)
def test_declare_builds_the_config_from_overrides(node) -> None:
    config = declare(node, specs_for(Config(), DESCRIPTIONS), build)
    assert config == Config(20.0, Mode.FAST, (1, 2))


@pytest.mark.parametrize('node', [['--ros-args', '-p', 'rate:=500.0']], indirect=True)
def test_declare_refuses_a_bad_start_up_value_naming_it(node) -> None:
    with pytest.raises(StartRefusedError, match=r'rate 500.0 Hz must be in \(0, 100\]') as err:
        declare(node, specs_for(Config(), DESCRIPTIONS), build)
    assert isinstance(err.value.__cause__, ParameterError)


def test_range_and_read_only_are_enforced_by_the_runtime(node) -> None:
    specs = specs_for(Config(), DESCRIPTIONS, read_only=('ids',), ranges={'rate': (1, 100)})
    declare(node, specs, build)
    results = node.set_parameters([ros.Parameter('rate', value=200.0),
                                   ros.Parameter('ids', value=[3])])
    assert [r.successful for r in results] == [False, False]


def test_on_change_refuses_with_the_builders_reason_and_keeps_the_config(node) -> None:
    specs = specs_for(Config(), DESCRIPTIONS)
    state = {'config': declare(node, specs, build)}

    def apply(changes: dict) -> None:
        state['config'] = Config(**{**state['config'].__dict__, **changes})

    on_change(node, specs, apply)
    refused = node.set_parameters([ros.Parameter('rate', value=0.0)])[0]
    assert not refused.successful and refused.reason == 'rate 0.0 Hz must be in (0, 100]'
    assert state['config'].rate == 50.0
    assert node.set_parameters([ros.Parameter('rate', value=25.0)])[0].successful
    assert state['config'].rate == 25.0


def test_diagnostic_array_carries_each_health(node) -> None:
    healths = [Health.of('bus', Level.WARN, 'slow', {'rate': 40}, hardware_id='/dev/tty0'),
               Health('servo 1', Level.OK, 'ok')]
    array = diagnostic_array(healths, node.get_clock().now().to_msg(), 'bus_node')
    assert [s.name for s in array.status] == ['bus_node: bus', 'bus_node: servo 1']
    first = array.status[0]
    assert (first.message, first.hardware_id) == ('slow', '/dev/tty0')
    assert [(kv.key, kv.value) for kv in first.values] == [('rate', '40')]
    assert first.level in (1, b'\x01')     # the DDS backend's int, rclpy's bytes


def test_stamps_round_trip_and_clamp(node) -> None:
    from worm_common import messages
    msg = stamp_header(messages.JointState(), 3_250_000_001)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 250_000_001)
    assert stamp_ns(msg.header.stamp) == 3_250_000_001
    assert stamp_seconds(msg.header.stamp) == pytest.approx(3.250000001)
    assert stamp_ns(stamp_header(msg, -5).header.stamp) == 0


def test_spec_descriptor_picks_the_range_kind() -> None:
    assert ParameterSpec('n', 3, 'count', range=(1, 9)).descriptor().integer_range[0].to_value == 9
    assert ParameterSpec('x', 0.5, 'gain', range=(0, 1)).descriptor().floating_point_range
