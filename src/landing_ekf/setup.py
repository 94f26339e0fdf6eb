from setuptools import find_packages, setup

package_name = 'landing_ekf'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='landing team',
    maintainer_email='dev@example.com',
    description='Kalman fusion of vision, IMU, velocity and sonar.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'landing_ekf_node = landing_ekf.entry:main',
        ],
    },
)
