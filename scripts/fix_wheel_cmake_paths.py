#!/usr/bin/env python3
"""Rewrite the build-image paths baked into the ROS 2 wheels' CMake files.

The ros-jazzy-* wheels were built in a manylinux image; about twenty exported
CMake files under ``<venv>/share/*/cmake/`` name that image's Python include
directory and numpy include directory, and CMake refuses non-existent include
paths. This rewrites them to this interpreter's directories. Idempotent: a
file already rewritten is left alone. Usage: fix_wheel_cmake_paths.py VENV
"""

import pathlib
import sys
import sysconfig

import numpy

IMAGE_PATHS = {
    "/opt/python/cp311-cp311/include/python3.11": sysconfig.get_paths()["include"],
    "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include": numpy.get_include(),
}


def main(venv: str) -> int:
    rewritten = 0
    for path in pathlib.Path(venv, "share").glob("*/cmake/**/*.cmake"):
        text = path.read_text(encoding="utf-8", errors="surrogateescape")
        fixed = text
        for image_path, local_path in IMAGE_PATHS.items():
            fixed = fixed.replace(image_path, local_path)
        if fixed != text:
            path.write_text(fixed, encoding="utf-8", errors="surrogateescape")
            rewritten += 1
    if rewritten:
        print(f"setup: rewrote build-image include paths in {rewritten} CMake file(s)")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    sys.exit(main(sys.argv[1]))
