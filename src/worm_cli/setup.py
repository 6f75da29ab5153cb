"""Setup for worm_cli (the worm command and its launcher): colcon (ament_python) and pip alike."""

from setuptools import find_packages, setup


package_name = 'worm_cli'


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['worm_common', 'worm_dds', 'pyyaml>=6,<7'],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='The worm command: run, topic, param, launch and doctor, and the verbs of the '
                'other packages.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'worm = worm_cli.entry_points:worm',
        ],
        'worm.verbs': [
            'run = worm_cli.verbs.run:register',
            'topic = worm_cli.verbs.topic:register',
            'launch = worm_cli.verbs.launch:register',
            'param = worm_cli.verbs.param:register',
            'doctor = worm_cli.verbs.doctor:register',
            'action = worm_cli.verbs.action:register',
        ],
    },
)
