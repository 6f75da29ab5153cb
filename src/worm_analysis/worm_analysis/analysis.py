"""From bag paths to a Report: what ``worm bag compare`` computes."""

from __future__ import annotations

from dataclasses import dataclass
import math

from worm_analysis.compare import compare_joints, controller_metrics, displacement_per_cycle
from worm_analysis.errors import CompareOptionError, NotEnoughDataError
from worm_analysis.loop_health import DIAGNOSTICS, twin_loop
from worm_analysis.report import Report
from worm_bag.reader import (
    controller_series,
    CONTROLLER_STATE,
    gait_series,
    GAIT_STATUS,
    joint_series,
    odom_series,
    ODOMETRY,
    read_bag,
    skipped_text,
)


__all__ = ['CompareOptions', 'build_report']


@dataclass(frozen=True)
class CompareOptions:
    """Topics and limits of a comparison; ``None`` topics take the defaults below."""

    topic_a: str | None = None
    topic_b: str | None = None
    odom: str = '/worm/odom'
    gait_status: str = '/worm/gait/status'
    controller_state: str = '/worm/controller/state'
    max_lag: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_lag) and self.max_lag > 0):
            raise CompareOptionError(f'max_lag {self.max_lag!r}: expected a positive number of '
                                     'seconds')
        for name in ('topic_a', 'topic_b', 'odom', 'gait_status', 'controller_state'):
            topic = getattr(self, name)
            if topic is not None and not str(topic).startswith('/'):
                raise CompareOptionError(f'{name} {topic!r}: expected an absolute topic name '
                                         '(starting with /)')

    def topics(self, two_bags: bool) -> tuple[str, str]:
        """A and b: hardware vs twin in one bag, or the same topic in two runs."""
        a = self.topic_a or '/worm/joint_states'
        b = self.topic_b or (a if two_bags else '/worm/twin/joint_states')
        return a, b


def build_report(bag_a: str, bag_b: str | None = None,
                 options: CompareOptions = CompareOptions()) -> Report:
    """
    Compare joints (required), and add displacement and controller tracking where present.

    With two bags, ``a`` comes from the first and ``b`` from the second, and each stream's time
    starts at 0 (the runs were recorded at different times).
    """
    a_topic, b_topic = options.topics(bag_b is not None)
    extra = {options.odom, options.gait_status, options.controller_state, DIAGNOSTICS}
    data_a = read_bag(bag_a, {a_topic, *extra} | ({b_topic} if bag_b is None else set()))
    data_b = read_bag(bag_b, {b_topic, *extra}) if bag_b is not None else data_a
    series_a = joint_series(data_a, a_topic)
    series_b = joint_series(data_b, b_topic)
    joints = compare_joints(series_a, series_b, max_lag=options.max_lag,
                            relative_time=bag_b is not None)
    runs = {'a': data_a} if bag_b is None else {'a': data_a, 'b': data_b}
    notes: list[str] = []
    skipped: dict[str, dict[str, int]] = {}
    for data, joint in ((data_a, series_a), (data_b, series_b)):
        if joint.skipped:
            skipped[f'{data.path}:{joint.topic}'] = {**joint.skipped, 'total': joint.total}
            notes.append(f'{data.path}: {joint.topic}: '
                         f'{skipped_text(joint.skipped, joint.total)}')
    displacement, controllers = {}, {}
    for label, data in runs.items():
        if data.has(options.odom, ODOMETRY):
            gait = (gait_series(data, options.gait_status)
                    if data.has(options.gait_status, GAIT_STATUS) else None)
            try:
                displacement[label] = displacement_per_cycle(odom_series(data, options.odom),
                                                             gait)
            except NotEnoughDataError as err:
                notes.append(f'{data.path}: displacement skipped: {err}')
        else:
            notes.append(f'{data.path}: no {options.odom} [{ODOMETRY}]: no displacement')
        if data.has(options.controller_state, CONTROLLER_STATE):
            metrics = []
            for series in controller_series(data, options.controller_state):
                if series.skipped:
                    skipped[f'{data.path}:{series.topic}:{series.law}'] = {
                        **series.skipped, 'total': series.total}
                    notes.append(f'{data.path}: {series.topic} ({series.law}): '
                                 f'{skipped_text(series.skipped, series.total)}')
                try:
                    metrics.append(controller_metrics(series))
                except NotEnoughDataError as err:
                    notes.append(f'{data.path}: {err}')
            controllers[label] = metrics
        else:
            notes.append(f'{data.path}: no {options.controller_state} [{CONTROLLER_STATE}]: '
                         'no tracking metrics')
    twin = {label: loop for label, data in runs.items()
            if (loop := twin_loop(data)) is not None}
    bags = (bag_a,) if bag_b is None else (bag_a, bag_b)
    return Report(bags, a_topic, b_topic, joints, displacement, controllers, tuple(notes), twin,
                  skipped)
