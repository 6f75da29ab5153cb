"""
Action types for the DDS backend: the messages rosidl generates for an ``.action`` file.

An action ``pkg/action/Name`` is, as rosidl_generator builds it, the messages ``Name_Goal``,
``Name_Result`` and ``Name_Feedback`` (the three parts of the file), the services
``Name_SendGoal`` (``{UUID goal_id, Name_Goal goal}`` → ``{bool accepted, Time stamp}``) and
``Name_GetResult`` (``{UUID goal_id}`` → ``{int8 status, Name_Result result}``) and the message
``Name_FeedbackMessage`` (``{UUID goal_id, Name_Feedback feedback}``), all in ``pkg/action``.
Canceling uses ``action_msgs/srv/CancelGoal``, the status topic
``action_msgs/msg/GoalStatusArray``.

:func:`action_definitions` turns an ``.action`` text into those definitions for the type store;
:func:`action_class` gives the class with rclpy's layout (``Goal``, ``Result``, ``Feedback``,
``Impl.SendGoalService`` ...).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
import re
from typing import Any

from worm_dds.errors import InterfaceError


__all__ = ['CANCEL_GOAL', 'action_class', 'action_definitions', 'action_files',
           'split_action']

#: The service every action cancels through, as action_msgs/srv/CancelGoal.srv defines it.
CANCEL_GOAL = (
    'action_msgs/GoalInfo goal_info',
    'int8 ERROR_NONE=0\nint8 ERROR_REJECTED=1\nint8 ERROR_UNKNOWN_GOAL_ID=2\n'
    'int8 ERROR_GOAL_TERMINATED=3\nint8 return_code\naction_msgs/GoalInfo[] goals_canceling',
)

_SEPARATOR = re.compile(r'^---[ \t]*$', re.MULTILINE)


def split_action(text: str) -> tuple[str, str, str]:
    """The goal, result and feedback parts of an ``.action`` file's text."""
    parts = _SEPARATOR.split(text)
    if len(parts) != 3:
        raise InterfaceError(f'an .action file has three parts separated by ---, not '
                             f'{len(parts)}')
    goal, result, feedback = parts
    return goal, result, feedback


def _texts(pkg: str, base: str, text: str) -> dict[str, str]:
    goal, result, feedback = split_action(text)
    prefix = f'{pkg}/action/{base}'
    return {
        f'{prefix}_Goal': goal,
        f'{prefix}_Result': result,
        f'{prefix}_Feedback': feedback,
        f'{prefix}_SendGoal_Request': (f'unique_identifier_msgs/UUID goal_id\n'
                                       f'{prefix}_Goal goal'),
        f'{prefix}_SendGoal_Response': 'bool accepted\nbuiltin_interfaces/Time stamp',
        f'{prefix}_GetResult_Request': 'unique_identifier_msgs/UUID goal_id',
        f'{prefix}_GetResult_Response': f'int8 status\n{prefix}_Result result',
        f'{prefix}_FeedbackMessage': (f'unique_identifier_msgs/UUID goal_id\n'
                                      f'{prefix}_Feedback feedback'),
    }


def action_definitions(actions: dict[str, str]) -> dict[str, Any]:
    """Type-store definitions of actions ``{'pkg/action/Name': text}`` and of CancelGoal."""
    from rosbags.typesys import get_types_from_msg
    texts: dict[str, str] = {}
    for name, text in actions.items():
        pkg, kind, base = name.split('/')
        if kind != 'action':
            raise InterfaceError(f'{name!r} is not an action type (pkg/action/Name)')
        texts.update(_texts(pkg, base, text))
    for part, text in zip(('Request', 'Response'), CANCEL_GOAL, strict=True):
        texts[f'action_msgs/srv/CancelGoal_{part}'] = text
    types: dict[str, Any] = {}
    for name, text in texts.items():   # parsed as a message, stored under its own name
        pkg, kind, base = name.split('/')
        parsed = get_types_from_msg(text, f'{pkg}/{"msg" if kind == "srv" else kind}/{base}')
        types[name] = next(iter(parsed.values()))
    return types


def action_files(folder: Path, pkg: str) -> dict[str, str]:
    """``{'pkg/action/Name': text}`` of the ``.action`` files in ``folder`` (none if absent)."""
    if not folder.is_dir():
        return {}
    return {f'{pkg}/action/{path.stem}': path.read_text(encoding='utf-8')
            for path in sorted(folder.glob('*.action'))}


class _Impl:
    """rclpy's ``Action.Impl``: the services and messages an action is carried by."""

    SendGoalService: Any
    GetResultService: Any
    CancelGoalService: Any
    FeedbackMessage: Any
    GoalStatusMessage: Any


@cache
def action_class(name: str) -> type[Any]:
    """The action ``pkg/action/Name``: ``Goal``, ``Result``, ``Feedback``, ``Impl`` (rclpy's)."""
    from worm_dds.typesupport import message_class
    parts = name.split('/')
    if len(parts) != 3 or parts[1] != 'action':
        raise InterfaceError(f'{name!r} is not an action type (pkg/action/Name)')

    def service(srv: str) -> type[Any]:
        return type(srv.rsplit('/', 1)[1], (), {
            'Request': message_class(f'{srv}_Request'),
            'Response': message_class(f'{srv}_Response'), '__ros_type__': srv})

    impl = type('Impl', (_Impl,), {
        'SendGoalService': service(f'{name}_SendGoal'),
        'GetResultService': service(f'{name}_GetResult'),
        'CancelGoalService': service('action_msgs/srv/CancelGoal'),
        'FeedbackMessage': message_class(f'{name}_FeedbackMessage'),
        'GoalStatusMessage': message_class('action_msgs/msg/GoalStatusArray'),
    })
    return type(parts[2], (), {
        'Goal': message_class(f'{name}_Goal'), 'Result': message_class(f'{name}_Result'),
        'Feedback': message_class(f'{name}_Feedback'), 'Impl': impl, '__ros_type__': name})
