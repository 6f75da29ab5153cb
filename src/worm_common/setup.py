"""Setup for worm_common (the node kit): colcon (ament_python) and plain pip alike."""

from setuptools import find_packages, setup


package_name = 'worm_common'


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed', 'fastdds_discovery.xml']},
    # The runtime is rclpy (a ROS 2 install, or PyPI's wheels) or, where it is missing, the
    # built-in one: extra dds (worm_dds, which brings cyclonedds).
    install_requires=['worm_description'],
    extras_require={'dds': ['worm_dds'], 'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='The node kit: the runtime seam, message classes, parameters, diagnostics.',
    license='Apache-2.0',
    python_requires='>=3.10',
)
