from glob import glob

from setuptools import find_packages, setup

package_name = 'esc_common'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # one folder per car: esc.yaml (the ESC's calibration), plant.yaml (the physics)
        *((f'share/{package_name}/{car.rstrip("/")}', glob(f'{car}*.yaml'))
          for car in sorted(glob('config/vehicles/*/'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description='Shared pieces of the ESC stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': []},
)
