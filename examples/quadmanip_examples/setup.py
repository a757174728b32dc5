import glob

from setuptools import find_packages, setup

package_name = "quadmanip_examples"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob.glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="quadmanip maintainers",
    maintainer_email="maintainers@quadmanip.org",
    description="An example control law (cascaded PD with gravity feed-forward) and a plain rclpy node running it.",
    license="Apache-2.0",
    entry_points={
        "quadmanip.controllers": [
            "cascaded_pd = quadmanip_examples.cascaded_pd:CascadedPD",
        ],
        "console_scripts": [
            "cascaded_pd_node = quadmanip_examples.cascaded_pd_node:main",
        ],
    },
)
