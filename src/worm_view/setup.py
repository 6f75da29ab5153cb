"""Setup for worm_view: colcon (ament_python) and plain pip alike."""

from glob import glob
import os

from setuptools import find_packages, setup


package_name = 'worm_view'


def _share(folder: str, pattern: str) -> tuple[str, list[str]]:
    files = sorted(glob(os.path.join(folder, pattern)))
    return (os.path.join('share', package_name, folder), files)


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        _share('layouts', '*.json'),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['worm_description', 'worm_common', 'worm_dds', 'worm_sim',
                      'foxglove-sdk>=0.30.3,<0.31'],
    extras_require={'test': ['pytest', 'websockets>=13,<18']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='A Foxglove WebSocket view of the worm robot and its twin.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'view = worm_view.entry_points:view',
        ],
        'worm.verbs': [
            'view = worm_view.verbs.view:register',
        ],
    },
)
