"""Setup for worm_description: colcon (ament_python) and plain pip alike."""

from setuptools import find_packages, setup


package_name = 'worm_description'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['py.typed']},
    install_requires=['numpy>=1.26,<3'],
    extras_require={'test': ['pytest', 'hypothesis']},
    zip_safe=True,
    maintainer='Worm robot developers',
    maintainer_email='worm-robot@users.noreply.github.com',
    description='Robot parameters, shared errors and diagnostic levels of the worm robot.',
    license='Apache-2.0',
    python_requires='>=3.10',
)
