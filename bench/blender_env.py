"""What the headless-Blender benchmarks share: the add-on (as polycube_shape_space) and the
native module on sys.path, from the CMake build dir or its python/ folder."""

import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def add_build_dir_argument(parser):
    parser.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))


def put_on_path(build_dir):
    if os.path.isdir(os.path.join(build_dir, "python")):   # the CMake build dir
        build_dir = os.path.join(build_dir, "python")
    d = tempfile.mkdtemp(prefix="polycube_bench_")
    os.symlink(os.path.join(ROOT, "addon"), os.path.join(d, "polycube_shape_space"))
    sys.path[:0] = [d, build_dir]
