# The extension zip: layout, manifest (tomllib), the platform wheel of the native module, and
# that the packaged add-on loads the module from the wheel in a fresh interpreter.

import base64
import hashlib
import os
import subprocess
import sys
import textwrap
import tomllib
import zipfile

import pytest

from conftest import BUILD_DIR, ROOT


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    import glob
    assert glob.glob(os.path.join(BUILD_DIR, "polycube*.so")), "native module not built in " + BUILD_DIR
    out = tmp_path_factory.mktemp("dist")
    res = subprocess.run([sys.executable, os.path.join(ROOT, "addon", "build_extension.py"),
                          "--build-dir", os.path.dirname(BUILD_DIR), "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return out


def test_zip_layout_and_manifest(built):
    with open(os.path.join(ROOT, "addon", "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    zpath = built / ("polycube_shape_space-%s.zip" % version)
    assert zpath.exists()
    with zipfile.ZipFile(zpath) as z:
        names = set(z.namelist())
        for f in ("blender_manifest.toml", "__init__.py", "properties.py", "operators.py",
                  "panels.py", "mesh_io.py", "hex_io.py", "native.py"):
            assert f in names
        assert "build_extension.py" not in names
        assert not any("__pycache__" in n for n in names)
        m = tomllib.loads(z.read("blender_manifest.toml").decode())
        assert m["schema_version"] == "1.0.0"
        assert m["id"] == "polycube_shape_space"
        assert m["blender_version_min"] == "4.2.0"
        assert m["platforms"] == ["linux-x64"]
        assert m["type"] == "add-on"
        wheel = "polycube-%s-cp311-cp311-linux_x86_64.whl" % version
        assert m["wheels"] == ["./wheels/" + wheel]
        assert "wheels/" + wheel in names
        z.extract("wheels/" + wheel, built / "x")
    with zipfile.ZipFile(built / "x" / "wheels" / wheel) as w:
        wn = w.namelist()
        so = [n for n in wn if n.startswith("polycube") and n.endswith(".so")]
        assert len(so) == 1 and "cpython-311" in so[0]
        di = "polycube-%s.dist-info/" % version
        wheel_meta = w.read(di + "WHEEL").decode()
        assert "Tag: cp311-cp311-linux_x86_64" in wheel_meta
        assert "Root-Is-Purelib: false" in wheel_meta
        assert "Name: polycube" in w.read(di + "METADATA").decode()
        for line in w.read(di + "RECORD").decode().splitlines():
            path, h, size = line.split(",")
            if h:
                data = w.read(path)
                assert int(size) == len(data)
                d = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
                assert h == "sha256=" + d.decode()


def test_packaged_addon_loads_module_from_wheel(built, tmp_path):
    with open(os.path.join(ROOT, "addon", "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    pkg = tmp_path / "addons" / "polycube_shape_space"
    site = tmp_path / "site"
    with zipfile.ZipFile(built / ("polycube_shape_space-%s.zip" % version)) as z:
        z.extractall(pkg)
    whl = next((pkg / "wheels").glob("*.whl"))
    with zipfile.ZipFile(whl) as w:
        w.extractall(site)
    script = textwrap.dedent("""
        import sys
        sys.path[:0] = [%r, %r]
        import bpy, addon_utils
        addon_utils.enable("polycube_shape_space", default_set=True, handle_error=None)
        from polycube_shape_space import native
        assert native.module() is not None, native.error()
        assert native.module().__file__.startswith(%r), native.module().__file__
        print("WHEEL-OK")
    """ % (str(site), str(pkg.parent), str(site)))
    env = dict(os.environ, POLYCUBE_BUILD_DIR=str(tmp_path / "none"))
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, timeout=120, cwd=str(tmp_path))
    assert "WHEEL-OK" in res.stdout, res.stdout + res.stderr


def test_blender_installs_the_extension_zip(built, tmp_path):
    # Blender's own extension installer: unpacks the zip, installs the wheel, enables it.
    with open(os.path.join(ROOT, "addon", "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    zpath = built / ("polycube_shape_space-%s.zip" % version)
    script = textwrap.dedent("""
        import sys
        import bpy
        r = bpy.ops.extensions.package_install_files(filepath=%r, repo="user_default",
                                                     enable_on_install=True)
        assert r == {'FINISHED'}, r
        m = sys.modules["bl_ext.user_default.polycube_shape_space"]
        assert m.native.module() is not None, m.native.error()
        assert "site-packages" in m.native.module().__file__, m.native.module().__file__
        bpy.ops.mesh.primitive_cube_add()
        bpy.context.object.data.edges.foreach_set("use_seam", [True] * 12)
        assert bpy.ops.polycube.validate() == {'FINISHED'}
        assert bpy.context.object.polycube.patches == 6
        assert bpy.ops.polycube.generate() == {'FINISHED'}
        print("INSTALL-OK")
    """ % str(zpath))
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"),
               HOME=str(tmp_path / "home"), POLYCUBE_BUILD_DIR=str(tmp_path / "none"))
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, timeout=180, cwd=str(tmp_path))
    assert "INSTALL-OK" in res.stdout, res.stdout + res.stderr
