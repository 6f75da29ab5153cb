"""Reading YAML launch files: substitutions, conditions, groups, includes, node argv."""

from pathlib import Path
import textwrap

import pytest

from worm_cli.errors import LaunchError
from worm_cli.launch.description import (
    ExecuteAction,
    NodeAction,
    ParamFileArg,
    ParamValueArg,
    parse_launch,
    render_parameter_value,
)
from worm_cli.launch.substitutions import (
    parse_template,
    substitute,
    Substitution,
    SubstitutionContext,
)
from worm_dds.rosargs import parse_ros_args


LAUNCH = textwrap.dedent('''
    launch:
    - arg: {name: mode, default: sim, description: sim or hardware}
    - arg: {name: use_twin, default: 'true'}
    - let: {name: rate, value: '50'}
    - node:
        pkg: worm_sim
        exec: twin
        name: twin
        namespace: worm
        if: $(var use_twin)
        param:
        - {name: mode, value: $(var mode)}
        - {name: rate, value: $(var rate)}
        - {name: gains, value: [1.0, 2.0]}
        - {from: /cfg/twin.yaml}
        remap:
        - {from: joint_states, to: /hw/joint_states}
    - node: {pkg: worm_driver, exec: bus, unless: $(var use_twin), on_exit: shutdown}
    ''')


def test_if_condition_and_arg_substitution_select_and_fill_nodes() -> None:
    plan = parse_launch(LAUNCH, {'mode': 'twin'})
    assert [n.executable for n in plan.nodes] == ['twin']
    node = plan.nodes[0]
    assert node.namespace == '/worm'
    assert node.parameters == (ParamValueArg('mode', 'twin'), ParamValueArg('rate', 50),
                               ParamValueArg('gains', (1.0, 2.0)), ParamFileArg('/cfg/twin.yaml'))
    assert node.remaps == (('joint_states', '/hw/joint_states'),)


@pytest.mark.parametrize('value', ['false', 'FALSE', '0', ' False '])
def test_unless_branch_runs_when_condition_is_false(value: str) -> None:
    plan = parse_launch(LAUNCH, {'use_twin': value})
    assert [(n.executable, n.shutdown_on_exit) for n in plan.nodes] == [('bus', True)]


def test_bad_condition_value_is_refused() -> None:
    with pytest.raises(LaunchError, match=r"invalid condition expression 'maybe'.*'true', "):
        parse_launch(LAUNCH, {'use_twin': 'maybe'})


def test_undeclared_launch_argument_is_set_and_named_as_ros2_launch_sets_it() -> None:
    plan = parse_launch(LAUNCH, {'bogus': '1'})
    assert plan.undeclared == ('bogus',) and plan.configurations['bogus'] == '1'
    assert parse_launch(LAUNCH, {}).nodes == plan.nodes


def test_include_is_not_scoped_as_in_launch(tmp_path: Path) -> None:
    inner = tmp_path / 'inner.launch.yaml'
    inner.write_text('launch:\n- let: {name: set_inside, value: kept}\n'
                     '- push-ros-namespace: {namespace: pushed}\n')
    text = (f'launch:\n- include:\n    file: {inner}\n    arg: [{{name: given, value: g}}]\n'
            '- node: {pkg: p, exec: $(var set_inside), name: $(var given)}\n'
            f'- group: {{children: [{{include: {{file: {inner}}}}}]}}\n'
            '- node: {pkg: p, exec: after_group}\n')
    nodes = parse_launch(text, {}).nodes
    assert [(n.executable, n.name, n.namespace) for n in nodes] == [
        ('kept', 'g', '/pushed'), ('after_group', None, '/pushed')]


def test_missing_required_argument_is_refused() -> None:
    text = 'launch:\n- arg: {name: port, description: serial port}\n'
    with pytest.raises(LaunchError, match="missing required launch argument 'port'"):
        parse_launch(text, {})
    assert parse_launch(text, {'port': '/dev/ttyUSB0'}).configurations['port'] == '/dev/ttyUSB0'


def test_choices_are_enforced() -> None:
    text = 'launch:\n- arg: {name: m, default: a, choice: [{value: a}, {value: b}]}\n'
    with pytest.raises(LaunchError, match="'c' is not valid; valid options are: \\['a', 'b'\\]"):
        parse_launch(text, {'m': 'c'})


def test_node_argv_round_trips_through_ros_args_parsing() -> None:
    node = parse_launch(LAUNCH, {}).nodes[0]
    argv = node.node_argv()
    assert argv[:5] == ['--ros-args', '-r', '__node:=twin', '-r', '__ns:=/worm']
    args, rest = parse_ros_args(argv)
    assert rest == []
    assert (args.node_name, args.namespace) == ('twin', '/worm')
    assert [(p.name, p.value) for p in args.parameters] == [
        ('mode', 'sim'), ('rate', 50), ('gains', [1.0, 2.0])]
    assert args.param_files == ('/cfg/twin.yaml',)


@pytest.mark.parametrize('value', [True, 3, -2.5, 1e-9, 'text', '1.0', "it's", 'true', ''])
def test_rendered_parameter_values_keep_their_type(value: object) -> None:
    args, _ = parse_ros_args(['--ros-args', '-p', f'x:={render_parameter_value(value)}'])
    assert args.parameters[0].value == value
    assert type(args.parameters[0].value) is type(value)


def test_groups_scope_configurations_and_push_namespaces() -> None:
    text = textwrap.dedent('''
        launch:
        - let: {name: v, value: outer}
        - group:
            children:
            - push-ros-namespace: {namespace: worm}
            - let: {name: v, value: inner}
            - node: {pkg: p, exec: a, namespace: sim, args: '--x $(var v)'}
            - node: {pkg: p, exec: b, namespace: /abs}
            - group:
              - push_ros_namespace: {namespace: deeper}
              - node: {pkg: p, exec: c}
        - node: {pkg: p, exec: d, args: $(var v)}
        ''')
    nodes = parse_launch(text, {}).nodes
    assert [(n.executable, n.namespace) for n in nodes] == [
        ('a', '/worm/sim'), ('b', '/abs'), ('c', '/worm/deeper'), ('d', None)]
    assert nodes[0].arguments == ('--x', 'inner')
    assert nodes[3].arguments == ('outer',)


def test_group_condition_skips_its_children() -> None:
    text = 'launch:\n- group: {if: "false", children: [{node: {pkg: p, exec: a}}]}\n'
    assert parse_launch(text, {}).nodes == ()


def test_include_passes_arguments_and_inherits_configurations(tmp_path: Path) -> None:
    inner = tmp_path / 'inner.launch.yaml'
    inner.write_text('launch:\n- arg: {name: who}\n- node: {pkg: p, exec: $(var who), '
                     'name: $(var tag)}\n')
    text = (f'launch:\n- let: {{name: tag, value: t1}}\n- include:\n    file: {inner}\n'
            '    arg: [{name: who, value: hello}]\n')
    nodes = parse_launch(text, {}).nodes
    assert [(n.executable, n.name) for n in nodes] == [('hello', 't1')]


def test_include_of_missing_file_is_named(tmp_path: Path) -> None:
    text = f'launch:\n- include: {{file: {tmp_path}/none.launch.yaml}}\n'
    with pytest.raises(LaunchError, match='none.launch.yaml'):
        parse_launch(text, {})


def test_find_pkg_share_and_env_substitutions_use_the_context() -> None:
    ctx = SubstitutionContext(environ={'ROBOT': 'worm'},
                              find_share=lambda pkg: Path('/share') / pkg)
    text = ('launch:\n- node: {pkg: p, exec: x, param: [{from: '
            '"$(find-pkg-share worm_sim)/config/$(env ROBOT).yaml"}], '
            'args: "$(env MISSING fallback) $(optenv MISSING)"}\n')
    node = parse_launch(text, {}, context=ctx).nodes[0]
    assert node.parameters == (ParamFileArg('/share/worm_sim/config/worm.yaml'),)
    assert node.arguments == ('fallback', '')  # as launch: an empty substitution is an argument


@pytest.mark.parametrize(('text', 'message'), [
    ('launch:\n- node: {pkg: p, exec: x, name: "bad name"}\n', 'node name must not contain'),
    ('launch:\n- node: {pkg: p, exec: x, namespace: "9ns"}\n', 'must not have a token'),
    ('launch:\n- node: {pkg: p, exec: x, colour: red}\n', r'Unexpected key\(s\).*colour'),
    ('launch:\n- node: {pkg: p}\n', "Can not find attribute 'exec'"),
    ('launch:\n- node: {pkg: p, exec: x, on_exit: restart}\n', 'expected to be shutdown'),
    ('launch:\n- timer: {period: 1}\n', "unknown launch action 'timer'"),
    ('nodes: []\n', "one top-level key, 'launch'"),
    ('launch:\n- node: {pkg: p, exec: $(var nope)}\n', "launch configuration 'nope' does not"),
    ('launch:\n- node: {pkg: p, exec: x, param: [{name: a, value: [1, b]}]}\n',
     'items of uniform type'),
    ('launch:\n- node: {pkg: p, exec: $(eval 1)}\n', "unknown substitution 'eval'"),
])
def test_malformed_launch_files_raise_launch_error(text: str, message: str) -> None:
    with pytest.raises(LaunchError, match=message):
        parse_launch(text, {})


def test_templates_parse_nested_and_quoted_arguments() -> None:
    parsed = parse_template("a$(env X '$(var y) z')b")
    assert parsed[0] == 'a' and parsed[2] == 'b'
    sub = parsed[1]
    assert isinstance(sub, Substitution) and sub.name == 'env'
    ctx = SubstitutionContext(configurations={'y': 'Y'}, environ={})
    assert substitute("a$(env X '$(var y) z')b", ctx) == 'aY zb'
    assert substitute(r'cost \$(var y)', ctx) == 'cost $(var y)'


@pytest.mark.parametrize('text', ['$(var', '$()', '$(var x', "$(env 'open)"])
def test_malformed_templates_raise(text: str) -> None:
    with pytest.raises(LaunchError, match='bad substitution syntax'):
        parse_template(text)


def test_node_without_name_or_namespace_adds_only_ros_args_flag() -> None:
    assert NodeAction('p', 'x').node_argv() == ['--ros-args']
    assert NodeAction('p', 'x', arguments=('a',), ros_arguments=('--log-level', 'debug')
                      ).node_argv() == ['a', '--ros-args', '--log-level', 'debug', '--ros-args']


def test_args_are_split_as_launch_splits_them_substituted_values_whole() -> None:
    text = ('launch:\n- arg: {name: port, default: /tmp/a b}\n'
            "- node: {pkg: p, exec: x, args: \"--link $(var port) --name=$(var port)x 'q r'\", "
            'ros_args: "--log-level $(var port)"}\n')
    node = parse_launch(text, {}).nodes[0]
    assert node.arguments == ('--link', '/tmp/a b', '--name=/tmp/a bx', 'q r')
    assert node.ros_arguments == ('--log-level', '/tmp/a b')


def test_node_env_entries_reach_that_nodes_process_only() -> None:
    from worm_cli.launch.runner import plan_processes
    text = textwrap.dedent('''\
        launch:
        - arg: {name: rt, default: dds}
        - node:
            pkg: worm_gait
            exec: planner
            env:
            - {name: WORM_RUNTIME, value: $(var rt)}
        - node: {pkg: worm_control, exec: controller}
        ''')
    plan = parse_launch(text, {})
    assert [n.env for n in plan.nodes] == [(('WORM_RUNTIME', 'dds'),), ()]
    specs = plan_processes(plan, command=lambda n: ['true'])
    assert [s.env for s in specs] == [(('WORM_RUNTIME', 'dds'),), ()]


def test_node_env_entry_without_a_value_is_refused_by_name() -> None:
    text = 'launch:\n- node: {pkg: worm_gait, exec: planner, env: [{name: X}]}\n'
    with pytest.raises(LaunchError, match="Can not find attribute 'value' in Entity 'env'"):
        parse_launch(text, {})


def test_executable_entries_are_processes_in_file_order() -> None:
    text = textwrap.dedent('''
        launch:
        - arg: {name: greeting, default: 'hello world'}
        - node: {pkg: worm_gait, exec: planner}
        - executable:
            cmd: echo -n $(var greeting)
            name: say
            cwd: /tmp
            on_exit: shutdown
            env: [{name: A, value: '1'}]
        - executable: {cmd: sleep 5, respawn: 'true', respawn_delay: '0.5'}
        ''')
    plan = parse_launch(text, {})
    assert [n.executable for n in plan.nodes] == ['planner']
    first, say, sleep = plan.ordered()
    assert isinstance(first, NodeAction)
    assert say == ExecuteAction(('echo', '-n', 'hello world'), 'say', '/tmp',
                                shutdown_on_exit=True, env=(('A', '1'),))
    assert sleep == ExecuteAction(('sleep', '5'), respawn=True, respawn_delay=0.5)


@pytest.mark.parametrize('body, message', [
    ('{name: x}', "Can not find attribute 'cmd' in Entity 'executable'"),
    ("{cmd: ''}", "'cmd' is empty"),
    ('{cmd: ls, on_exit: restart}', 'on_exit of Entity executable expected to be shutdown'),
    ('{cmd: ls, shell: "true"}', r"Unexpected key\(s\) found in `executable`: \['shell'\]"),
])
def test_malformed_executables_are_refused(body: str, message: str) -> None:
    with pytest.raises(LaunchError, match=message):
        parse_launch(f'launch:\n- executable: {body}\n', {})


def test_shown_defaults_are_the_including_files(tmp_path: Path) -> None:
    # As ros2 launch -s: an argument is shown as first declared (the including file's); one
    # declared only in the included file shows the value the include passes, if it passes one.
    inner = tmp_path / 'inner.launch.yaml'
    inner.write_text(textwrap.dedent('''
        launch:
        - arg: {name: port, default: /dev/ttyUSB0, description: inner port}
        - arg: {name: mode, default: torque, description: inner mode}
        - arg: {name: rate, default: '5', description: inner rate}
        '''))
    outer = textwrap.dedent(f'''
        launch:
        - arg: {{name: port, default: /tmp/virtual, description: outer port}}
        - include:
            file: {inner}
            arg:
            - {{name: port, value: $(var port)}}
            - {{name: mode, value: servo}}
        ''')
    shown = {a.name: (a.default, a.description) for a in parse_launch(outer, {}).arguments}
    assert shown == {'port': ('/tmp/virtual', 'outer port'), 'mode': ('servo', 'inner mode'),
                     'rate': ('5', 'inner rate')}
