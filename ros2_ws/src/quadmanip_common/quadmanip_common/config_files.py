"""Find a package's installed configuration files (``share/<package>/config``).

Uses the ament index as ``ros2 run`` does; falls back to the source tree's
``ros2_ws/src/<package>/config`` so the cores also work from a plain checkout.
"""

from __future__ import annotations

import os

import yaml
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

_SOURCE_TREE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))  # ros2_ws/src


def config_dir(package: str) -> str:
    try:
        return os.path.join(get_package_share_directory(package), "config")
    except (PackageNotFoundError, OSError):  # not installed, or no ament index set up
        return os.path.join(_SOURCE_TREE, package, "config")


def config_file(package: str, *relative: str) -> str:
    return os.path.join(config_dir(package), *relative)


def read_yaml(path: str, error_type: type):
    """The parsed content of the YAML file ``path``; ``error_type`` (a ValueError) names the file on failure."""
    try:
        with open(path, encoding="utf-8") as stream:
            return yaml.safe_load(stream)
    except OSError as error:
        raise error_type(f"{path}: cannot read: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise error_type(f"{path}: malformed YAML: {error}") from error
