from glob import glob

from setuptools import find_packages, setup

package_name = 'esc_coordinator'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description='Brake coordinator of the ESC (Choi and Choi 2014, Sec. VI): yaw moment to wheel pressures.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': [
        'coordinator = esc_coordinator.coordinator_node:main',
    ]},
)
