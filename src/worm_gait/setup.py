"""Setup for worm_gait: colcon (ament_python) and plain pip alike."""

from glob import glob
import os

from setuptools import find_packages, setup


package_name = 'worm_gait'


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
        _share('launch', '*.launch.yaml'),
        _share('config', '*.yaml'),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['worm_description', 'numpy>=1.26,<3', 'scipy>=1.10,<2',
                      'matplotlib>=3.6,<4'],
    # The node (and the `worm` verb) need the runtime; the cores need only worm_description.
    extras_require={'node': ['worm_common'], 'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='Kinematics, gaits and the gait planner of the worm robot.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'planner = worm_gait.entry_points:planner',
        ],
        'worm.verbs': [
            'gait = worm_gait.verbs.gait:register',
        ],
    },
)
