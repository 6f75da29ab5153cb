"""Setup for worm_analysis: colcon (ament_python) and plain pip alike."""

from setuptools import find_packages, setup


package_name = 'worm_analysis'


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['worm_bag', 'worm_sim', 'worm_description', 'numpy>=1.26,<3',
                      'matplotlib>=3.6,<4', 'scipy>=1.10', 'pyyaml>=6,<7'],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='Comparison of hardware and twin runs from bags, and the twin fitted to a run.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'worm_bag.commands': [
            'calibrate = worm_analysis.verbs:add_calibrate',
            'compare = worm_analysis.verbs:add_compare',
        ],
    },
)
