"""ament_python package frictiondamper_ros (also pip-installable without ROS)."""

from pathlib import Path

from setuptools import find_packages, setup

package_name = "frictiondamper_ros"
here = Path(__file__).resolve().parent


def _share_tree(folder: str) -> list[tuple[str, list[str]]]:
    """Install every file below ``folder`` under ``share/<package>/<folder>``, keeping sub-directories."""
    entries: dict[str, list[str]] = {}
    for path in sorted((here / folder).rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            relative = path.relative_to(here)
            entries.setdefault(str(Path("share", package_name, relative.parent)), []).append(str(relative))
    return sorted(entries.items())


FLEET = ["dask[distributed]>=2024.1", "pyarrow>=14", "tqdm>=4.60"]

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*", "benchmarks"]),
    # The message definitions the bag writer needs without ROS (bag/interfaces/README.md), with their licence.
    package_data={"frictiondamper_ros.bag": ["interfaces/LICENSE", "interfaces/README.md", "interfaces/*/msg/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *_share_tree("config"),
        *_share_tree("bags"),
        *_share_tree("launch"),
    ],
    python_requires=">=3.10",
    # Only what pip must bring on a machine without ROS. rclpy and the message packages come from the ROS
    # distribution (rosdep keys in package.xml); standalone installs take them from the `ros` extra.
    install_requires=["numpy>=1.24", "scipy>=1.10", "PyYAML>=6", "mcap>=1.1", "zstandard>=0.21", "lz4>=4"],
    extras_require={
        "ros": ["ros-jazzy-rclpy[fastrtps]>=7.1", "ros-jazzy-common-interfaces>=5.3"],
        "plot": ["matplotlib>=3.7"],
        # Fleet analysis: many recordings on a Dask cluster, results as Parquet (frictiondamper_ros.analysis.fleet).
        "fleet": FLEET,
        "test": [
            *FLEET,  # so that CI runs the fleet tests
            "matplotlib>=3.7",  # and the chart tests, without the ros extra too
            "pytest>=7",
            "pytest-xdist>=3.5",  # the README's test command runs the suite in two workers (-n 2)
            "hypothesis>=6",
            "catkin_pkg>=1.0",
            "colcon-common-extensions>=0.3",
            "rosbags>=0.10",
            "ruff>=0.6",
            "import-linter>=2.0",
        ],
    },
    zip_safe=True,
    maintainer="frictiondamper_ros maintainers",
    maintainer_email="maintainers@users.noreply.frictiondamperros.example",
    description="Railway-wheel squeal monitor predicting ring-damper friction dissipation (ROS 2 Jazzy).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "frictiondamper = frictiondamper_ros.cli.main:main",
            "squeal_monitor = frictiondamper_ros.ros.squeal_monitor:main",
            "wheel_rig = frictiondamper_ros.ros.wheel_rig:main",
        ],
    },
)
