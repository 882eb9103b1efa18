from glob import glob

from setuptools import find_packages, setup

package_name = 'esc_ros'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/foxglove', glob('foxglove/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description=('ROS glue of the ESC stack: message conversions, node base, bags, recorder, '
                 'replay, Foxglove bridge.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': [
        'recorder = esc_ros.recorder_node:main',
        'replay = esc_ros.replay:main',
        'bag_recover = esc_ros.bag_recover:main',
        'foxglove_bridge = esc_ros.foxglove_bridge_node:main',
        'layout_figure = esc_ros.layout_figure:main',
    ]},
)
