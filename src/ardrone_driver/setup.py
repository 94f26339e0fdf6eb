from glob import glob

from setuptools import find_packages, setup

package_name = 'ardrone_driver'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/camera', glob('../../config/camera/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='landing team',
    maintainer_email='dev@example.com',
    description='AR.Drone 2.0 driver on the real wire protocol.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'ardrone_driver = ardrone_driver.entry:main',
            'navdata_dump = ardrone_driver.navdata_dump:main',
            'pave_dump = ardrone_driver.pave_dump:main',
        ],
    },
)
