"""Find this package's installed configuration files (``share/<pkg>/config``).

Uses the ament index as ``ros2 run`` does; falls back to the source tree's
``config/`` so the cores also work from a plain checkout.
"""

from __future__ import annotations

import os

PACKAGE = "quadmanip_control"


def config_dir() -> str:
    try:
        from ament_index_python.packages import (
            PackageNotFoundError,
            get_package_share_directory,
        )

        try:
            return os.path.join(get_package_share_directory(PACKAGE), "config")
        except (PackageNotFoundError, OSError):  # not installed, or no ament index set up
            pass
    except ImportError:
        pass
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "config")


def config_file(*relative: str) -> str:
    return os.path.join(config_dir(), *relative)


def read_yaml(path: str, error_type: type):
    """The parsed content of the YAML file ``path``; ``error_type`` (a ValueError) names the file on failure."""
    import yaml

    try:
        with open(path, encoding="utf-8") as stream:
            return yaml.safe_load(stream)
    except OSError as error:
        raise error_type(f"{path}: cannot read: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise error_type(f"{path}: malformed YAML: {error}") from error
