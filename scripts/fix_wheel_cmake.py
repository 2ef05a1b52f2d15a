"""Rewrite the foreign include paths in the ROS 2 Jazzy wheels' CMake exports.

The interface wheels were built in a manylinux image; their exported CMake files
name that machine's Python and numpy include directories
(/opt/python/cp3NN-cp3NN/...). Building our own interfaces against them fails
unless those paths point at this venv's. Idempotent: a second run changes nothing.
"""
import pathlib
import re
import sys
import sysconfig

import numpy

PY_INCLUDE = re.compile(r"/opt/python/cp3\d+-cp3\d+/include/python3\.\d+")
NUMPY_INCLUDE = re.compile(
    r"/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/(?:_core|core)/include")


def main() -> int:
    prefix = pathlib.Path(sys.prefix)
    py_include = sysconfig.get_paths()["include"]
    np_include = numpy.get_include()
    changed = 0
    for path in (prefix / "share").rglob("*.cmake"):
        text = path.read_text(errors="surrogateescape")
        if "/opt/python/" not in text:
            continue
        new = NUMPY_INCLUDE.sub(np_include, PY_INCLUDE.sub(py_include, text))
        if new != text:
            path.write_text(new, errors="surrogateescape")
            changed += 1
    left = [str(p) for p in (prefix / "share").rglob("*.cmake")
            if "/opt/python/" in p.read_text(errors="surrogateescape")]
    print(f"fix_wheel_cmake: {changed} file(s) rewritten", file=sys.stderr)
    if left:
        print("fix_wheel_cmake: foreign paths remain in: " + ", ".join(left[:5]),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
