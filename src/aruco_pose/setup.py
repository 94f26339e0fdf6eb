from glob import glob

from setuptools import find_packages, setup

package_name = 'aruco_pose'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/pads', glob('../../config/pads/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='landing team',
    maintainer_email='dev@example.com',
    description='ArUco landing-pad pose estimator.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'aruco_pose_node = aruco_pose.entry:main',
            'detect_folder = aruco_pose.detect_folder:main',
            'calibrate = aruco_pose.calib.cli:main',
        ],
    },
)
