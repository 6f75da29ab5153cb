"""Setup for worm_bag: colcon (ament_python) and plain pip alike."""

from setuptools import find_packages, setup


package_name = 'worm_bag'


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed']},
    # Recording on a robot computer: rosbags and the runtime; no pybullet, scipy or matplotlib
    # (the analysis of runs is worm_analysis).
    install_requires=['worm_common', 'worm_dds', 'worm_cli', 'numpy>=1.26,<3', 'pyyaml>=6,<7',
                      'rosbags>=0.11,<0.12'],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='rosbag2 bags without ROS: record them, read them.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'record = worm_bag.entry_points:record',
        ],
        'worm.verbs': [
            'bag = worm_bag.verbs.bag:register',
        ],
        'worm_bag.sources': [
            'runtime = worm_bag.runtime_source:make_source',
        ],
    },
)
