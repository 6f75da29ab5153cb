"""From bag paths to a Report: what ``worm bag compare`` computes."""

from __future__ import annotations

from dataclasses import dataclass
import math

from worm_analysis.compare import (
    compare_joints,
    controller_metrics,
    ControllerMetrics,
    Displacement,
    displacement_per_cycle,
)
from worm_analysis.errors import CompareOptionError, NotEnoughDataError
from worm_analysis.labels import DEFAULT_HARDWARE, DEFAULT_TWIN, HARDWARE, streams_of, TWIN
from worm_analysis.loop_health import DIAGNOSTICS, shared_domain, twin_loop, TwinLoop
from worm_analysis.report import DisplacementSource, Report
from worm_bag.reader import (
    BagData,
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
    #: The robot's own odometry (the hardware's displacement).
    odom: str = '/worm/odom'
    gait_status: str = '/worm/gait/status'
    controller_state: str = '/worm/controller/state'
    max_lag: float = 1.0
    #: The twin's odometry (the twin's displacement).
    odom_twin: str = '/worm/twin/odom'

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_lag) and self.max_lag > 0):
            raise CompareOptionError(f'max_lag {self.max_lag!r}: expected a positive number of '
                                     'seconds')
        for name in ('topic_a', 'topic_b', 'odom', 'odom_twin', 'gait_status',
                     'controller_state'):
            topic = getattr(self, name)
            if topic is not None and not str(topic).startswith('/'):
                raise CompareOptionError(f'{name} {topic!r}: expected an absolute topic name '
                                         '(starting with /)')
        if self.odom == self.odom_twin:
            raise CompareOptionError(f'odom and odom_twin are both {self.odom!r}: expected the '
                                     'robot odometry and the twin odometry on two topics')

    def topics(self, two_bags: bool) -> tuple[str, str]:
        """The reference and the compared topic: hardware vs twin, or one topic in two runs."""
        a = self.topic_a or DEFAULT_HARDWARE
        b = self.topic_b or (a if two_bags else DEFAULT_TWIN)
        return a, b


def _displacement(data: BagData, topic: str, gait_topic: str, source: DisplacementSource,
                  notes: list[str]) -> Displacement | None:
    gait = gait_series(data, gait_topic) if data.has(gait_topic, GAIT_STATUS) else None
    try:
        return displacement_per_cycle(odom_series(data, topic), gait)
    except NotEnoughDataError as err:
        notes.append(f'{data.path}: {source.whose} displacement skipped: {err}')
        return None


def build_report(bag_a: str, bag_b: str | None = None,
                 options: CompareOptions = CompareOptions()) -> Report:
    """
    Compare joints (required), and add displacement and controller tracking where present.

    One bag: the hardware against the twin (or the two topics given); the displacement from
    both odometries where present. Two bags: the same topic in each run, each stream's time
    starting at 0 (the runs were recorded at different times).
    """
    a_topic, b_topic = options.topics(bag_b is not None)
    streams = streams_of(a_topic, b_topic, bag_a, bag_b)
    extra = {options.odom, options.odom_twin, options.gait_status, options.controller_state,
             DIAGNOSTICS}
    data_a = read_bag(bag_a, {a_topic, *extra} | ({b_topic} if bag_b is None else set()))
    data_b = read_bag(bag_b, {b_topic, *extra}) if bag_b is not None else data_a
    series_a = joint_series(data_a, a_topic)
    series_b = joint_series(data_b, b_topic)
    joints = compare_joints(series_a, series_b, max_lag=options.max_lag,
                            relative_time=bag_b is not None)
    # Per run: its label (None: one bag, sections named by their role) and its data.
    runs: list[tuple[str | None, BagData]] = (
        [(None, data_a)] if bag_b is None
        else [(streams[0].label, data_a), (streams[1].label, data_b)])
    notes: list[str] = []
    skipped: dict[str, dict[str, int]] = {}
    for data, joint in ((data_a, series_a), (data_b, series_b)):
        if joint.skipped:
            skipped[f'{data.path}:{joint.topic}'] = {**joint.skipped, 'total': joint.total}
            notes.append(f'{data.path}: {joint.topic}: '
                         f'{skipped_text(joint.skipped, joint.total)}')
    displacement: dict[str, Displacement] = {}
    sources: dict[str, DisplacementSource] = {}
    controllers: dict[str, list[ControllerMetrics]] = {}
    twin: dict[str, TwinLoop] = {}
    for run, data in runs:
        odometries = ((HARDWARE, options.odom), (TWIN, options.odom_twin))
        present = [(whose, topic) for whose, topic in odometries if data.has(topic, ODOMETRY)]
        for whose, topic in present:
            source = DisplacementSource(whose, str(data.path), run)
            found = _displacement(data, topic, options.gait_status, source, notes)
            if found is not None:
                displacement[source.key] = found
                sources[source.key] = source
        if not present:
            notes.append(f'{data.path}: no {options.odom} or {options.odom_twin} [{ODOMETRY}]: '
                         'no displacement')
        elif len(present) == 1:
            whose, _ = present[0]
            missing, other = ((options.odom_twin, TWIN) if whose == HARDWARE
                              else (options.odom, HARDWARE))
            notes.append(f'{data.path}: no {missing} [{ODOMETRY}]: no {other} displacement')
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
            # The robot's controller drives the hardware.
            controllers[run or HARDWARE] = metrics
        else:
            notes.append(f'{data.path}: no {options.controller_state} [{CONTROLLER_STATE}]: '
                         'no tracking metrics')
        if (loop := twin_loop(data)) is not None:
            twin[run or TWIN] = loop
    bags = (bag_a,) if bag_b is None else (bag_a, bag_b)
    shared = next((s for _, data in runs if (s := shared_domain(data))), '')
    return Report(bags, streams, joints, displacement, controllers, tuple(notes), twin,
                  skipped, sources, shared)
