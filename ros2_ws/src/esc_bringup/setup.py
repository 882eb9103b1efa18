from setuptools import find_packages, setup

package_name = 'esc_bringup'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description='Process supervisor and run command of the ESC stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': [
        'run_stack = esc_bringup.run_stack:main',
        'replay = esc_bringup.deprecated:replay',
    ]},
)
