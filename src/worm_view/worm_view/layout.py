"""
The Foxglove layout shipped with worm_view, built with ``foxglove.layouts``.

One row: the 3D scene (the robot's URDF on the hardware's frames, the twin's as a translucent
ghost on the ``twin/`` frames beside it, both under ``world``) beside a column of plots (twin −
hardware per joint from ``twin/divergence``, the range reading), the gait's status, a Publish
panel for ``gait/command`` and the diagnostics summary. Topic names are under ``namespace``.
``layouts/worm_view.json`` in this package is :func:`layout_json` for ``/worm`` (a test checks);
``worm view --layout PATH`` writes it for Foxglove's *Import layout*.
"""

from __future__ import annotations

import json
from pathlib import Path

from worm_description.robot import default_robot
from worm_view.assets import URDF_URI
from worm_view.errors import LayoutError
from worm_view.scene import ROOT_FRAME, TWIN_PREFIX
from worm_view.topics import resolve


__all__ = ['SHIPPED', 'layout_json', 'write_layout']

#: The shipped layout, installed as share/worm_view/layouts/worm_view.json.
SHIPPED = Path(__file__).resolve().parent.parent / 'layouts' / 'worm_view.json'
_COLOURS = ('#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4')
_COMMAND = {'header': {'stamp': {'sec': 0, 'nanosec': 0}, 'frame_id': ''}, 'action': 1,
            'step_length': 0.02, 'phase_time': 1.0, 'cycles': 2, 'direction': 1,
            'stop_distance': 0.0}


def layout_json(namespace: str = '/worm') -> str:
    """The layout as Foxglove's layout JSON (sorted keys, indented, one trailing newline)."""
    import foxglove.layouts as fl

    def t(name: str) -> str:
        return resolve(name, namespace)
    urdf = {
        'robot': fl.BaseRendererUrdfLayerSettings(
            layer_id='foxglove.Urdf', instance_id='robot', label='robot', source_type='url',
            url=URDF_URI, frame_prefix='', display_mode='visual', order=1),
        'twin': fl.BaseRendererUrdfLayerSettings(
            layer_id='foxglove.Urdf', instance_id='twin', label='twin (ghost)',
            source_type='url', url=URDF_URI, frame_prefix=TWIN_PREFIX, display_mode='visual',
            opacity=0.4, fallback_color='#9ab8ff', order=2),
        'grid': fl.BaseRendererGridLayerSettings(
            layer_id='foxglove.Grid', instance_id='grid', label='grid', frame_id=ROOT_FRAME,
            size=1.0, divisions=20, order=0),
    }
    scene = fl.ThreeDeePanel(title='robot and twin', config=fl.ThreeDeeConfig(
        fixed_frame=ROOT_FRAME, follow_tf=ROOT_FRAME, layers=urdf,  # type: ignore[arg-type]
        camera_state=fl.ThreeDeeCameraState(distance=0.9, target_offset=(-0.19, 0.075, 0.0))))
    joints = default_robot().joint_names
    divergence = fl.PlotPanel(title='twin − hardware [rad]', config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=f'{t("twin/divergence")}.error[{i}]', label=name,
                             color=_COLOURS[i % len(_COLOURS)])
               for i, name in enumerate(joints)], show_legend=True))
    range_plot = fl.PlotPanel(title='range [m]', config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=f'{t("range")}.range', label='range')]))
    status = fl.RawMessagesPanel(title='gait status',
                                 config=fl.RawMessagesConfig(topic_path=t('gait/status')))
    publish = fl.PublishPanel(title='gait command', config=fl.PublishConfig(
        topic_name=t('gait/command'), datatype='worm_msgs/msg/GaitCommand',
        button_text='send', value=json.dumps(_COMMAND, indent=2)))
    diagnostics = fl.DiagnosticsSummaryPanel(
        title='diagnostics', config=fl.DiagnosticsSummaryConfig(topic_to_render='/diagnostics'))

    def column(*panels: fl.BasePanel) -> fl.SplitContainer:
        return fl.SplitContainer(direction='column',
                                 items=[fl.SplitItem(content=p) for p in panels])
    layout = fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=2, content=scene),
        fl.SplitItem(proportion=1, content=column(divergence, range_plot)),
        fl.SplitItem(proportion=1, content=column(status, publish, diagnostics))]))
    return json.dumps(json.loads(layout.to_json()), indent=2, sort_keys=True) + '\n'


def write_layout(path: str | Path, namespace: str = '/worm') -> Path:
    """Write :func:`layout_json` to ``path``; LayoutError naming the path if it cannot."""
    path = Path(path)
    if path.is_dir():
        raise LayoutError(f'{path} is a folder; name the layout file, e.g. {path}/worm.json')
    try:
        path.write_text(layout_json(namespace), encoding='utf-8')
    except OSError as err:
        raise LayoutError(f'cannot write the layout to {path}: {err.strerror}') from err
    return path
