from setuptools import find_packages, setup

package_name = 'landing_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['../../config/fastdds.xml', '../../config/landing.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='landing team',
    maintainer_email='dev@example.com',
    description='Starts the landing graph, records, replays and evaluates it; the pose demo.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'land = landing_bringup.entry:land',
            'preflight = landing_bringup.entry:preflight',
            'evaluate = landing_bringup.evaluate:main',
            'pose_demo = landing_bringup.pose_demo:main',
        ],
    },
)
