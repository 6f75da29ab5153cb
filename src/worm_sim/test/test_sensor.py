import math

import numpy as np
import pytest

from worm_common.robot import default_robot
from worm_sim.errors import SimConfigError
from worm_sim.scene import Box, Scene, wall
from worm_sim.sensor import (
    cone_directions,
    nearness_colour,
    RadiationType,
    RangeSensor,
    RangeSensorConfig,
)
from worm_sim.world import PhysicsConfig, World


FAST = PhysicsConfig(rate=500, solver_iterations=50)


def _reading(scene: Scene, **sensor: object):
    with World(physics=FAST, scene=scene) as w:
        w.step(10)
        return RangeSensor(w, RangeSensorConfig(**sensor)).read()  # type: ignore[arg-type]


def test_range_to_a_wall_is_its_distance_from_the_head() -> None:
    reading = _reading(Scene((wall('w', 0.5),)))
    assert reading.range == pytest.approx(0.5, abs=1e-3)
    assert reading.radiation_type is RadiationType.ULTRASOUND
    assert reading.field_of_view == pytest.approx(math.radians(15))


def test_range_to_a_box_on_the_beam_axis() -> None:
    height = default_robot().sensor_height + default_robot().links[0].size[2] / 2
    box = Box('b', (0.05, 0.05, 0.05), (0.325, 0.0, height))
    assert _reading(Scene((box,))).range == pytest.approx(0.3, abs=1e-3)


def test_ground_hits_are_masked() -> None:
    reading = _reading(Scene(), mount_pitch=0.4)
    assert reading.range == math.inf
    assert all(r == math.inf for r in reading.ray_ranges)


def test_echo_below_min_range_reads_minus_inf() -> None:
    assert _reading(Scene((wall('w', 0.01),)), min_range=0.02).range == -math.inf


def test_nothing_within_max_range_reads_plus_inf() -> None:
    assert _reading(Scene((wall('w', 1.5),)), max_range=1.0).range == math.inf


def test_cone_rays_are_unit_and_inside_the_field_of_view() -> None:
    dirs = cone_directions(math.radians(20), 16)
    assert dirs.shape == (16, 3)
    assert np.linalg.norm(dirs, axis=1) == pytest.approx(np.ones(16))
    angles = np.arccos(np.clip(dirs[:, 0], -1, 1))
    assert angles.max() == pytest.approx(math.radians(10))
    assert angles.min() == 0.0


def test_colour_is_white_without_echo_and_changes_as_the_obstacle_nears() -> None:
    assert nearness_colour(math.inf, 0.02, 4.0) == (1.0, 1.0, 1.0)
    assert nearness_colour(3.9, 0.02, 4.0) != nearness_colour(0.1, 0.02, 4.0)


def test_sensor_config_refuses_bad_values() -> None:
    with pytest.raises(SimConfigError, match='ray_count 0'):
        RangeSensorConfig(ray_count=0)
    with pytest.raises(SimConfigError, match='min_range'):
        RangeSensorConfig(min_range=5.0, max_range=4.0)
