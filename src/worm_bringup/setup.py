"""Setup for worm_bringup: colcon (ament_python) and plain pip alike."""

from glob import glob
import os

from setuptools import find_packages, setup


package_name = 'worm_bringup'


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
        _share('config', '*'),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['worm_common', 'worm_driver', 'worm_sim', 'worm_gait', 'worm_control',
                      'worm_bag', 'worm_analysis', 'worm_cli'],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='Scenario launch files, the RViz view and the main job of the worm robot.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
        ],
        'worm.verbs': [
            'demo = worm_bringup.verbs.demo:register',
        ],
    },
)
