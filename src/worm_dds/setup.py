"""Setup for worm_dds (the built-in runtime): colcon (ament_python) and plain pip alike.

The worm_msgs .msg files are the one source of the custom messages. A build copies them into this
package's data (``worm_dds/interfaces/worm_msgs/msg``) so that the DDS backend finds them under
a plain, non-editable pip install; an editable install reads them from ``src/worm_msgs``.
"""

from glob import glob
import os
import shutil

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py


package_name = 'worm_dds'
here = os.path.dirname(os.path.abspath(__file__))
msg_source = os.path.join(here, '..', 'worm_msgs', 'msg')


class BuildWithInterfaces(build_py):
    """build_py that also copies the worm_msgs .msg and .action files into the built package."""

    def run(self) -> None:
        """Build the package, then add the interface definitions."""
        super().run()
        for kind in ('msg', 'action'):
            target = os.path.join(self.build_lib, package_name, 'interfaces', 'worm_msgs', kind)
            os.makedirs(target, exist_ok=True)
            for path in sorted(glob(os.path.join(msg_source, '..', kind, f'*.{kind}'))):
                shutil.copy(path, target)


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed']},
    cmdclass={'build_py': BuildWithInterfaces},
    install_requires=[
        'worm_common',
        'cyclonedds>=11.0.1,<12',
        'rosbags>=0.11,<0.12',
        'numpy>=1.26,<3',
        'pyyaml>=6,<7',
    ],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='A ROS 2 Jazzy compatible node runtime over Cyclone DDS, where rclpy is missing.',
    license='Apache-2.0',
    python_requires='>=3.10',
)
