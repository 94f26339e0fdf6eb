from glob import glob

from setuptools import find_packages, setup

package_name = 'ardrone_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/camera', glob('../../config/camera/*.yaml')),
        ('share/' + package_name + '/pads', glob('../../config/pads/*.yaml')),
        ('share/' + package_name + '/sim', glob('../../config/sim/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='landing team',
    maintainer_email='dev@example.com',
    description='Simulated AR.Drone 2.0: landing pad rendering with exact ground truth.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': ['ardrone_emulator = ardrone_sim.emulator_main:main',
                                      'ardrone_sim_node = ardrone_sim.entry:main']},
)
