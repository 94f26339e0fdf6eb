from setuptools import find_packages, setup

package_name = 'landing_bench'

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
    description='Benchmarks and campaigns of the landing system.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'bench_calibrate = landing_bench.bench_calibrate:main',
            'bench_landing = landing_bench.bench_landing:main',
            'bench_sim = landing_bench.bench_sim:main',
            'bench_link = landing_bench.bench_link:main',
            'bench_replay = landing_bench.bench_replay:main',
            'bench_aruco = landing_bench.bench_aruco:main',
            'bench_dds = landing_bench.bench_dds:main',
            'bench_driver = landing_bench.bench_driver:main',
            'bench_search_view = landing_bench.bench_search_view:main',
            'bench_blur = landing_bench.bench_blur:main',
            'bench_ekf = landing_bench.bench_ekf:main',
            'docs_tables = landing_bench.docs_tables:main',
        ],
    },
)
