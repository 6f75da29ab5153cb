"""The DDS backend's Node in-process: parameters, names, logging, clock, timers."""

from __future__ import annotations

import logging

import pytest

from worm_dds.errors import NameValidationError
from worm_dds.parameter import (
    FloatingPointRange,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    Parameter,
    ParameterAlreadyDeclaredException,
    ParameterDescriptor,
    ParameterNotDeclaredException,
    SetParametersResult,
)
from worm_dds.rclpy_api import spin_once
from worm_dds.typesupport import message_class


def test_declared_parameter_takes_dash_p_override(node_factory) -> None:
    node = node_factory(args=['--ros-args', '-p', 'rate:=25.0', '-p', 'probe:ids:=[1, 2]'])
    assert node.declare_parameter('rate', 50.0).value == 25.0
    assert node.declare_parameter('ids', [7]).value == [1, 2]
    assert node.declare_parameter('port', '/dev/ttyUSB0').value == '/dev/ttyUSB0'


def test_override_of_the_wrong_type_is_refused_like_rclpy(node_factory) -> None:
    node = node_factory(args=['--ros-args', '-p', 'rate:=25'])
    with pytest.raises(InvalidParameterTypeException, match="'rate'.*expecting type 'DOUBLE'"):
        node.declare_parameter('rate', 50.0)


def test_double_declaration_and_undeclared_access_raise(node_factory) -> None:
    node = node_factory()
    node.declare_parameter('gain', 1.0)
    with pytest.raises(ParameterAlreadyDeclaredException, match='gain'):
        node.declare_parameter('gain', 2.0)
    with pytest.raises(ParameterNotDeclaredException, match='missing'):
        node.get_parameter('missing')


def test_set_parameters_checks_type_range_and_callbacks(node_factory) -> None:
    node = node_factory()
    desc = ParameterDescriptor(floating_point_range=[
        FloatingPointRange(from_value=0.0, to_value=10.0, step=0.0)])
    node.declare_parameter('kp', 1.0, desc)
    assert node.set_parameters([Parameter('kp', value=3.0)])[0].successful
    bad_type = node.set_parameters([Parameter('kp', value='x')])[0]
    assert not bad_type.successful and 'Wrong parameter type' in bad_type.reason
    out_of_range = node.set_parameters([Parameter('kp', value=11.0)])[0]
    assert not out_of_range.successful and 'out of range' in out_of_range.reason

    def veto(params):
        ok = all(p.value != 7.0 for p in params)
        return SetParametersResult(successful=ok, reason='' if ok else 'kp 7.0 is cursed')
    node.add_on_set_parameters_callback(veto)
    vetoed = node.set_parameters([Parameter('kp', value=7.0)])[0]
    assert not vetoed.successful and vetoed.reason == 'kp 7.0 is cursed'
    assert node.get_parameter('kp').value == 3.0


def test_declaration_rejected_by_callback_raises(node_factory) -> None:
    node = node_factory()
    node.add_on_set_parameters_callback(
        lambda ps: SetParametersResult(successful=False, reason='no'))
    with pytest.raises(InvalidParameterValueException, match='no'):
        node.declare_parameter('x', 1)


def test_names_resolve_with_namespace_private_and_remap(node_factory) -> None:
    node = node_factory('planner', ['--ros-args', '-r', '__ns:=/worm', '-r', 'range:=/sonar'],
                        namespace='ignored')
    assert node.get_fully_qualified_name() == '/worm/planner'
    assert node.resolve_topic_name('joint_setpoints') == '/worm/joint_setpoints'
    assert node.resolve_topic_name('~/state') == '/worm/planner/state'
    assert node.resolve_topic_name('range') == '/sonar'
    with pytest.raises(NameValidationError, match='topic name'):
        node.create_publisher(message_class('std_msgs/msg/String'), 'bad name', 10)


def test_invalid_node_name_is_refused(node_factory) -> None:
    with pytest.raises(NameValidationError, match='node name'):
        node_factory('9lives')


def test_logger_throttle_and_once_filter_per_call_site(node_factory, caplog) -> None:
    node = node_factory('chatty')
    caplog.set_level(logging.INFO)
    for _ in range(5):
        node.get_logger().warning('throttled', throttle_duration_sec=60.0)
        node.get_logger().info('once', once=True)
    assert [r.getMessage() for r in caplog.records].count('throttled') == 1
    assert [r.getMessage() for r in caplog.records].count('once') == 1
    assert caplog.records[0].name == 'chatty'


@pytest.mark.parametrize(('second', 'match'), [
    (('warning', {}), 'Logger severity cannot be changed between calls'),
    (('info', {'throttle_duration_sec': 1.0}), 'Requested logging filters cannot be changed'),
])
def test_a_call_site_keeps_its_severity_and_filters_as_in_rclpy(node_factory, second: tuple,
                                                                 match: str) -> None:
    logger = node_factory('fickle').get_logger()
    with pytest.raises(ValueError, match=match):
        for severity, kwargs in (('info', {}), second):
            getattr(logger, severity)('text', **kwargs)     # one call site, two calls


def test_calls_from_different_places_may_use_different_severities(node_factory) -> None:
    logger = node_factory('steady').get_logger()
    for ok in (True, False, True):
        if ok:
            logger.info('fine')
        else:
            logger.warning('not fine')
    with pytest.raises(ValueError, match='filter parameters cannot be changed'):
        for period in (1.0, 2.0):
            logger.warning('throttled', throttle_duration_sec=period)


def test_use_sim_time_follows_clock_messages(node_factory) -> None:
    sim = node_factory('sim_probe', ['--ros-args', '-p', 'use_sim_time:=true'])
    assert sim.get_clock().ros_time_is_active
    clock_pub = sim.create_publisher(message_class('rosgraph_msgs/msg/Clock'), '/clock', 10)
    msg = message_class('rosgraph_msgs/msg/Clock')()
    msg.clock.sec = 1234
    for _ in range(50):
        clock_pub.publish(msg)
        spin_once(sim, timeout_sec=0.1)
        if sim.get_clock().now().nanoseconds == 1234 * 10**9:
            break
    assert sim.get_clock().now().nanoseconds == 1234 * 10**9


def test_timer_fires_at_its_period_without_busy_waiting(node_factory) -> None:
    import time
    node = node_factory('timed')
    calls: list[float] = []
    node.create_timer(0.05, lambda: calls.append(time.monotonic()))
    cpu0 = time.process_time()
    end = time.monotonic() + 0.6
    while time.monotonic() < end:
        spin_once(node, timeout_sec=end - time.monotonic())
    gaps = [b - a for a, b in zip(calls, calls[1:], strict=False)]
    assert 9 <= len(calls) <= 13
    assert all(0.03 < g < 0.08 for g in gaps)
    assert time.process_time() - cpu0 < 0.15


def _spin_until(executor, check, timeout: float = 5.0) -> bool:
    import time
    end = time.monotonic() + timeout
    while not check() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    return bool(check())


def test_executor_serves_every_triggered_subscription(node_factory) -> None:
    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('many')
    js = message_class('sensor_msgs/msg/JointState')
    got: dict[str, list[float]] = {'a': [], 'b': [], 'c': []}
    pubs = {}
    for topic in got:
        node.create_subscription(js, topic, lambda m, t=topic: got[t].append(m.position[0]), 10)
        pubs[topic] = node.create_publisher(js, topic, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    assert _spin_until(executor, lambda: all(p.get_subscription_count() for p in pubs.values()))
    for n, pub in enumerate(pubs.values()):
        pub.publish(js(position=[float(n)]))
    assert _spin_until(executor, lambda: all(got.values()))
    assert got == {'a': [0.0], 'b': [1.0], 'c': [2.0]}


def test_subscription_created_in_a_callback_is_served(node_factory) -> None:
    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('grows')
    js = message_class('sensor_msgs/msg/JointState')
    late: list[float] = []
    made = []

    def first(msg) -> None:
        if not made:
            made.append(node.create_subscription(js, 'late', lambda m: late.append(
                m.position[0]), 10))
    node.create_subscription(js, 'first', first, 10)
    pub_first, pub_late = node.create_publisher(js, 'first', 10), node.create_publisher(
        js, 'late', 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    assert _spin_until(executor, lambda: pub_first.get_subscription_count() == 1)
    pub_first.publish(js())
    assert _spin_until(executor, lambda: made and pub_late.get_subscription_count() == 1)
    pub_late.publish(js(position=[7.0]))
    assert _spin_until(executor, lambda: late == [7.0])


def test_subscription_destroyed_by_another_callback_is_not_served(node_factory) -> None:
    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('shrinks')
    js = message_class('sensor_msgs/msg/JointState')
    seen: list[str] = []
    victim = None

    def killer(msg) -> None:
        seen.append('killer')
        node.destroy_subscription(victim)
    node.create_subscription(js, 'kill', killer, 10)
    victim = node.create_subscription(js, 'victim', lambda m: seen.append('victim'), 10)
    pubs = [node.create_publisher(js, t, 10) for t in ('kill', 'victim')]
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    assert _spin_until(executor, lambda: all(p.get_subscription_count() for p in pubs))
    pubs[1].publish(js())  # the victim has data waiting ...
    pubs[0].publish(js())  # ... when the killer's callback destroys it
    assert _spin_until(executor, lambda: 'killer' in seen)
    for _ in range(5):
        executor.spin_once(timeout_sec=0.02)
    assert seen in (['killer'], ['victim', 'killer'])


def test_a_wake_up_from_the_context_is_reset_so_the_executor_waits_again(node_factory) -> None:
    from worm_dds.context import get_default_context
    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('woken')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.spin_once(timeout_sec=0.01)
    get_default_context().wake_all()          # what a signal's wake-up byte does
    executor.spin_once(timeout_sec=0.01)
    assert executor._guard.read() is False, 'a raised guard makes every wait return at once'


def test_wakes_from_another_thread_never_leave_the_guard_raised(node_factory) -> None:
    import threading

    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('racing')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.spin_once(timeout_sec=0.01)
    done = threading.Event()

    def waker() -> None:                      # entities created while the executor spins
        for _ in range(3000):
            executor.wake()
        done.set()
    thread = threading.Thread(target=waker)
    thread.start()
    while not done.is_set():
        executor.spin_once(timeout_sec=0.001)
    thread.join()
    executor.spin_once(timeout_sec=0.01)
    executor.spin_once(timeout_sec=0.01)
    assert executor._guard.read() is False


@pytest.mark.parametrize('stop', ['executor', 'context'])
def test_a_shutdown_before_the_first_wait_ends_spin(node_factory, stop: str) -> None:
    import threading

    from worm_dds.context import get_default_context
    from worm_dds.executor import SingleThreadedExecutor
    node = node_factory('early')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    context = get_default_context()
    new_waker = context.new_waker

    def late_waker(*args: object) -> object:
        # The interleaving of the race: the shutdown runs while the spinning thread is still
        # making its guard (a DDS call that lets other threads run), so nothing raises it.
        if stop == 'executor':
            executor.shutdown()
        else:
            context.wake_all()
            context.shutdown()
        return new_waker(*args)

    context.new_waker = late_waker  # type: ignore[method-assign]
    errors: list[BaseException] = []

    def spin() -> None:
        try:
            executor.spin()
        except BaseException as err:  # ExternalShutdownException when the context stopped
            errors.append(err)
    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    thread.join(timeout=10.0)
    context.new_waker = new_waker  # type: ignore[method-assign]
    assert not thread.is_alive(), 'spin() slept through a shutdown that came before its wait'
    assert [type(e).__name__ for e in errors] == (
        [] if stop == 'executor' else ['ExternalShutdownException'])
