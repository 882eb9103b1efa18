from glob import glob

from setuptools import find_packages, setup

package_name = 'esc_evaluation'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/campaigns', glob('campaigns/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ESC stack maintainers',
    maintainer_email='esc-stack@example.org',
    description='Paper reproduction and FMVSS 126 evaluation of the ESC stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': [
        'reproduce_paper = esc_evaluation.paper:main',
        'fmvss126 = esc_evaluation.fmvss:main',
        'fault_table = esc_evaluation.fault_suite:main',
        'campaign = esc_evaluation.campaign:main',
    ]},
)
