# Headless Blender tests: bpy as a Python module, the add-on enabled from a symlink named
# polycube_shape_space, the native module from POLYCUBE_BUILD_DIR (default build/python).

import os
import sys
import tempfile

import pytest

# The shared checks in helpers.py report their operands as the tests' own asserts do.
pytest.register_assert_rewrite("helpers")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD_DIR = os.environ.get("POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python"))
if os.path.isdir(os.path.join(BUILD_DIR, "python")):   # given the CMake build dir itself
    BUILD_DIR = os.path.join(BUILD_DIR, "python")

_addon_parent = tempfile.mkdtemp(prefix="polycube_addon_")
os.symlink(os.path.join(ROOT, "addon"), os.path.join(_addon_parent, "polycube_shape_space"))
sys.path.insert(0, _addon_parent)
if os.path.isdir(BUILD_DIR):
    sys.path.insert(0, BUILD_DIR)

import bpy  # noqa: E402
import addon_utils  # noqa: E402

ADDON = "polycube_shape_space"


def enable_addon():
    if ADDON not in bpy.context.preferences.addons:
        addon_utils.enable(ADDON, default_set=True, handle_error=None)
    if not hasattr(bpy.ops.polycube, "validate") or not hasattr(bpy.types.Object, "polycube"):
        addon_utils.disable(ADDON)
        addon_utils.enable(ADDON, default_set=True, handle_error=None)
    return sys.modules[ADDON]


enable_addon()


def pytest_report_header(config):
    try:
        import polycube
        where = polycube.__file__
    except ImportError as exc:
        where = "NOT importable (%s)" % exc
    return "bpy %s, polycube module: %s" % (bpy.app.version_string, where)


@pytest.fixture
def pc():
    """The native module: the tests need the real solver, so a missing build is a failure."""
    import polycube
    return polycube


@pytest.fixture
def fresh():
    """A fresh empty file with the add-on enabled."""
    bpy.ops.wm.read_homefile(use_empty=True)
    enable_addon()
    yield bpy.context
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')


def pytest_configure(config):
    # Tiers: -m "not slow" is the fast loop; CI runs every tier.
    config.addinivalue_line("markers", "real: real meshes (Debian's libcgal-demo, the gmsh CAD parts)")
    config.addinivalue_line("markers", "slow: more than a few seconds")
