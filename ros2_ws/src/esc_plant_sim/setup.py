from glob import glob

from setuptools import find_packages, setup

package_name = 'esc_plant_sim'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/scenarios', glob('scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description='Vehicle plant simulator and offline runner of the ESC stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'plant_sim = esc_plant_sim.plant_sim_node:main',
            'recorder = esc_plant_sim.deprecated:recorder',
            'offline_run = esc_plant_sim.offline_cli:main',
            'bag_recover = esc_plant_sim.deprecated:bag_recover',
        ],
    },
)
