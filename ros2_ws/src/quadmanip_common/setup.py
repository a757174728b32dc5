from setuptools import find_packages, setup

package_name = "quadmanip_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="quadmanip maintainers",
    maintainer_email="maintainers@quadmanip.org",
    description="What the quadmanip simulator, controllers and bringup share: node runtime, QoS, wire codecs, "
                "config helpers, kernel decorator, protocol constants, validation.",
    license="Apache-2.0",
)
