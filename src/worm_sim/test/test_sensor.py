import math
import shutil

import numpy as np
import pytest

from worm_description.robot import default_robot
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


_GUI_PROBE = '''
import json
from worm_sim.scene import Scene, wall
from worm_sim.sensor import RangeSensor
from worm_sim.world import PhysicsConfig, World
out = []
for distance in (1.5, 0.2):
    with World(physics=PhysicsConfig(gui=True, rate=500, solver_iterations=50),
               scene=Scene((wall('w', distance),))) as w:
        sensor = RangeSensor(w)
        reading = sensor.read()
        first = list(sensor._lines)
        sensor.read()  # the second draw replaces the first one's lines
        out.append([reading.range, first, list(sensor._lines)])
print(json.dumps(out))
'''


@pytest.mark.skipif(shutil.which('xvfb-run') is None, reason='needs xvfb-run (Debian xvfb)')
def test_gui_draws_one_line_per_ray_and_redraws_in_place() -> None:
    import json
    import subprocess
    import sys
    proc = subprocess.run(['xvfb-run', '-a', sys.executable, '-c', _GUI_PROBE],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (far, *far_lines), (near, *near_lines) = json.loads(proc.stdout.strip().splitlines()[-1])
    assert far == pytest.approx(1.5, abs=1e-3) and near == pytest.approx(0.2, abs=1e-3)
    for first, second in (far_lines, near_lines):
        assert len(first) == RangeSensorConfig().ray_count and min(first) >= 0
        assert len(set(first)) == len(first) and second == first
