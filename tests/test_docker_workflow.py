"""
The GitHub workflow runs the README's commands and targets the README's Python and ROS.

It runs the quick start's test command, the ROS 2 build and `colcon test`; its scripts use only
variables it defines, its step references name steps of their job; the image, the workflow and
the README target one ROS distribution. Static checks: no runner is needed.
"""

from __future__ import annotations

import re
import shlex
from typing import Any

from packaging.version import Version
import pytest
import yaml

from tests.container_files import (
    ALWAYS_SET,
    ASSIGNED,
    code_blocks,
    commands,
    compose_services,
    dockerfile,
    github_workflow,
    IMAGE_ENV,
    is_prefix,
    readme_text,
    resolved_bases,
    split_commands,
    unquoted_shell,
    variables_used,
)


def _jobs() -> dict[str, Any]:
    return github_workflow()['jobs']


def _job_commands(job: dict[str, Any]) -> list[tuple[int, list[str]]]:
    """(step index, argv) of each simple command the job's run steps execute, in order."""
    return [(index, argv) for index, step in enumerate(job['steps']) if 'run' in step
            for argv in split_commands(step['run'])]


def test_workflow_runs_on_pushes_and_pull_requests() -> None:
    workflow = github_workflow()
    triggers = workflow.get('on', workflow.get(True))  # YAML 1.1 reads a bare `on` as true
    assert {'push', 'pull_request'} <= set(triggers)


def test_workflow_runs_the_quick_start_test_command_on_a_supported_python() -> None:
    readme = readme_text()
    quick = [argv for block in code_blocks(readme, 'Quick start')
             for argv, comment in commands(block) if 'test' in comment]
    assert quick, 'the quick start names no test command'
    minimum = re.search(r'^#+ Quick start.*Python ≥ (\d+\.\d+)', readme, flags=re.MULTILINE)
    assert minimum is not None
    for argv in quick:
        jobs = [job for job in _jobs().values()
                if any(a == argv for _, a in _job_commands(job))]
        assert jobs, f'no job runs {shlex.join(argv)}'
        for job in jobs:
            step = next(s for s in job['steps'] if s.get('run') and argv in split_commands(
                s['run']))
            assert step.get('working-directory', '.') == '.', step
            python = [s['with']['python-version'] for s in job['steps']
                      if s.get('uses', '').startswith('actions/setup-python')]
            assert python, 'the job runs on whatever Python the runner has'
            assert Version(str(python[0])) >= Version(minimum.group(1)), python


def test_workflow_builds_and_tests_with_the_readme_ros_commands() -> None:
    readme = readme_text()
    block = code_blocks(readme, 'With ROS 2')[0]
    steps = [argv for argv, _ in commands(block)]
    build = next(i for i, a in enumerate(steps) if a[:2] == ['colcon', 'build'])
    wanted = [a for a in steps[:build + 1] if a[0] != 'source']
    # The README's prose names the test command: "`colcon test` runs each package's tests".
    wanted += [shlex.split(c) for c in re.findall(r'`(colcon test[^`]*)` runs', readme)]
    built = len([a for a in steps[:build + 1] if a[0] != 'source']) - 1
    assert len(wanted) > built + 1, 'the README names no colcon test command'
    sources = [a for a in steps[:build] if a[0] == 'source']
    for job in _jobs().values():
        runs, hits, at = _job_commands(job), [], 0
        for argv in wanted:
            hit = next((k for k in range(at, len(runs)) if is_prefix(argv, runs[k][1])), None)
            if hit is None:
                break
            hits.append(hit)
            at = hit + 1
        if len(hits) == len(wanted):
            # Each run step is its own shell: colcon build's step sources what the README does.
            step = runs[hits[built]][0]
            before = [a for s, a in runs[:hits[built]] if s == step]
            for source in sources:
                assert source in before, shlex.join(source)
            return
    pytest.fail(f'no job runs {[shlex.join(a) for a in wanted]} in this order')


_GITHUB_SET = re.compile(r'(GITHUB|RUNNER|CI|ACTIONS)(_\w+)?')


def test_workflow_scripts_use_only_variables_the_workflow_defines() -> None:
    workflow = github_workflow()
    for name, job in workflow['jobs'].items():
        image = str(job.get('container', '')).split(':')[0].split('/')[-1]
        for step in job['steps']:
            if 'run' not in step:
                continue
            defined = set(workflow.get('env', {})) | set(job.get('env', {}))
            defined |= set(step.get('env', {})) | IMAGE_ENV.get(image, set()) | ALWAYS_SET
            script = unquoted_shell(re.sub(r'\$\{\{.*?\}\}', '', step['run']))
            defined |= set(ASSIGNED.findall(script))
            unknown = {v for v in variables_used(script) - defined if not _GITHUB_SET.fullmatch(v)}
            assert not unknown, (name, step.get('name'), sorted(unknown))


def test_workflow_expressions_name_steps_and_env_that_exist() -> None:
    workflow = github_workflow()
    for name, job in workflow['jobs'].items():
        ids = {s['id'] for s in job['steps'] if 'id' in s}
        env = set(workflow.get('env', {})) | set(job.get('env', {}))
        for step in job['steps']:
            text = yaml.safe_dump(step)
            for ref in re.findall(r'steps\.([\w-]+)\.', text):
                assert ref in ids, (name, step.get('name'), ref)
            for ref in re.findall(r'env\.(\w+)', text):
                assert ref in env | set(step.get('env', {})), (name, step.get('name'), ref)


def test_image_workflow_and_readme_target_one_ros_distribution() -> None:
    preamble, stages = dockerfile()
    distros = {'Dockerfile': resolved_bases(preamble, stages)[-1].split(':')[1].split('-')[0]}
    for name, job in _jobs().items():
        if 'container' in job:
            distros[f'workflow {name}'] = str(job['container']).split(':')[1].split('-')[0]
        for _, argv in _job_commands(job):
            if '--rosdistro' in argv:
                distros[f'workflow {name} {argv[0]}'] = argv[argv.index('--rosdistro') + 1]
    for path in re.findall(r'/opt/ros/(\w+)/', readme_text()):
        distros.setdefault('README', path)
        assert path == distros['README'], path
    images = {s['image'] for s in compose_services().values()}
    distros['compose image'] = images.pop().split(':')[1]
    assert len(set(distros.values())) == 1, distros
