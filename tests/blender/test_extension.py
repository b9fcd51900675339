# The extension zip a user installs: Blender's own manifest validator, one version everywhere,
# the native module as a self-contained manylinux wheel (auditwheel), the module from that wheel
# solving the example in a clean process, and Blender's installer installing the zip into a
# fresh user directory, where the whole workflow runs through the operators. The zip is built
# here (addon/build_extension.py, from the configured build/): a missing build fails, never
# skips.

import base64
import glob
import hashlib
import json
import os
import re
import subprocess
import sys
import textwrap
import tomllib
import zipfile

import bpy
import pytest

from conftest import BUILD_DIR, ROOT

# Building the wheel and the zip, auditwheel and Blender's validator and installer take about
# 30 s: the full tier runs them.
pytestmark = pytest.mark.slow

EXAMPLE = os.path.join(ROOT, "examples", "example.obj")
# The example's graph (examples/make_example.py): genus 1, a face with holes.
EXAMPLE_GRAPH = {"nodes": 36, "arcs": 54, "patches": 21, "genus": 1, "inner_loops": 3,
                 "dimension": 18}
BLENDER_SCRIPTS = bpy.utils.system_resource('SCRIPTS')
VALIDATOR = os.path.join(BLENDER_SCRIPTS, "addons_core", "bl_pkg", "cli", "blender_ext.py")
# Blender's list of extension tags; the validator checks `tags` against it when given.
VALID_TAGS = os.path.join(BLENDER_SCRIPTS, "modules", "_bpy_internal", "extensions", "tags.py")


def source_version():
    with open(os.path.join(ROOT, "addon", "blender_manifest.toml"), "rb") as f:
        return tomllib.load(f)["version"]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    assert glob.glob(os.path.join(BUILD_DIR, "polycube", "_core*.so")), "native module not built in " + BUILD_DIR
    out = tmp_path_factory.mktemp("dist")
    res = subprocess.run([sys.executable, os.path.join(ROOT, "addon", "build_extension.py"),
                          "--build-dir", os.path.dirname(BUILD_DIR), "--out", str(out)],
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stdout + res.stderr
    zpath = out / ("polycube_shape_space-%s.zip" % source_version())
    (wheel,) = out.glob("polycube-*.whl")
    assert zpath.exists()
    return {"zip": zpath, "wheel": wheel, "dir": out}


def test_blender_validator_accepts_the_zip(built):
    assert os.path.exists(VALIDATOR) and os.path.exists(VALID_TAGS)
    res = subprocess.run([sys.executable, VALIDATOR, "validate", "--output-type", "JSON",
                          "--valid-tags", VALID_TAGS, str(built["zip"])],
                         capture_output=True, text=True, timeout=120)
    messages = [json.loads(line) for line in res.stdout.splitlines() if line.strip()]
    errors = [m for m in messages if m[0] != "STATUS"]
    assert res.returncode == 0 and not errors, res.stdout + res.stderr
    assert any(m[1].startswith("Success") for m in messages), messages


def test_zip_layout_and_manifest(built):
    version = source_version()
    with zipfile.ZipFile(built["zip"]) as z:
        names = set(z.namelist())
        shipped = {n for n in names if n.endswith(".py")}
        addon_files = {os.path.relpath(p, os.path.join(ROOT, "addon")).replace(os.sep, "/")
                       for p in glob.glob(os.path.join(ROOT, "addon", "**", "*.py"), recursive=True)}
        assert shipped == addon_files - {"build_extension.py"}
        assert "__init__.py" in names and "blender_manifest.toml" in names
        assert not any("__pycache__" in n for n in names)
        m = tomllib.loads(z.read("blender_manifest.toml").decode())
    assert m["id"] == "polycube_shape_space" and m["type"] == "add-on"
    assert m["version"] == version and m["platforms"] == ["linux-x64"]
    assert len(m["tagline"]) <= 64
    assert set(m["permissions"]) == {"files"}
    assert m["wheels"] == ["./wheels/" + built["wheel"].name]
    assert "wheels/" + built["wheel"].name in names


def test_one_version_everywhere(built):
    """The manifest's version is the project's (CMake), the wheel's and the add-on's."""
    version = source_version()
    cache = open(os.path.join(os.path.dirname(BUILD_DIR), "CMakeCache.txt")).read()
    assert re.search(r"(?m)^CMAKE_PROJECT_VERSION:STATIC=%s$" % re.escape(version), cache)
    assert built["wheel"].name.startswith("polycube-%s-cp311-cp311-" % version)
    with zipfile.ZipFile(built["wheel"]) as w:
        meta = w.read("polycube-%s.dist-info/METADATA" % version).decode()
    assert re.search(r"(?m)^Version: %s$" % re.escape(version), meta)
    init = open(os.path.join(ROOT, "addon", "__init__.py")).read()
    assert "bl_info" not in init   # Blender 4.2+ reads the manifest; a second copy would drift


def test_wheel_is_the_package_and_needs_only_numpy(built):
    """The package polycube (its native core and the Python beside it); the batch's Dask,
    pyarrow and meshio are an extra, never what Blender's wheel needs."""
    with zipfile.ZipFile(built["wheel"]) as w:
        names = w.namelist()
        meta = next(w.read(n).decode() for n in names if n.endswith(".dist-info/METADATA"))
    assert any(re.fullmatch(r"polycube/_core\.cpython-311-[^/]+\.so", n) for n in names), names
    sources = {os.path.relpath(p, os.path.join(ROOT, "python")).replace(os.sep, "/")
               for p in glob.glob(os.path.join(ROOT, "python", "polycube", "**", "*.py"), recursive=True)}
    assert "polycube/batch/task.py" in sources and sources <= set(names)
    requires = re.findall(r"(?m)^Requires-Dist: (.*)$", meta)
    assert [r for r in requires if "extra ==" not in r] == ["numpy"], requires


def test_wheel_is_manylinux_and_carries_its_libraries(built):
    wheel = built["wheel"]
    tag = re.fullmatch(r"polycube-[^-]+-cp311-cp311-(manylinux_2_\d+_x86_64)\.whl", wheel.name)
    assert tag, wheel.name
    res = subprocess.run([sys.executable, "-m", "auditwheel", "show", "--json", str(wheel)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    show = json.loads(res.stdout)
    assert show["overall_tag"] == tag.group(1)
    assert show["external_libs"] == {}, show["external_libs"]
    with zipfile.ZipFile(wheel) as w:
        names = w.namelist()
        di = next(n.split("/")[0] for n in names if n.endswith(".dist-info/WHEEL"))
        assert "Tag: cp311-cp311-%s" % tag.group(1) in w.read(di + "/WHEEL").decode()
        assert "Root-Is-Purelib: false" in w.read(di + "/WHEEL").decode()
        for line in w.read(di + "/RECORD").decode().splitlines():
            path, h, size = line.split(",")
            if h:
                data = w.read(path)
                d = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=")
                assert int(size) == len(data) and h == "sha256=" + d.decode(), path
    grafted = [os.path.basename(n) for n in names if n.startswith("polycube.libs/")]
    for lib in ("libtbb", "libspqr", "libcholmod", "libalglib", "libosdCPU", "libgfortran"):
        assert any(g.startswith(lib + "-") for g in grafted), (lib, grafted)


def test_module_from_the_wheel_solves_the_example(built, tmp_path):
    """In a process that sees nothing of the build (no build dir, LD_LIBRARY_PATH empty), the
    wheel's module solves the example with only its own copies of the libraries it links, apart
    from those the manylinux policy lets it take from the system."""
    site = tmp_path / "site"
    with zipfile.ZipFile(built["wheel"]) as w:
        w.extractall(site)
        tag = re.search(r"(manylinux_2_\d+)_x86_64", built["wheel"].name).group(1)
    import auditwheel
    policies = json.load(open(os.path.join(os.path.dirname(auditwheel.__file__), "policy",
                                           "manylinux-policy.json")))
    allowed = next(p["lib_whitelist"] for p in policies if p["name"] == tag)
    script = textwrap.dedent("""
        import json, sys
        import numpy
        def mapped():
            return {line.split()[-1] for line in open("/proc/self/maps") if ".so" in line}
        before = mapped()
        sys.path.insert(0, %r)
        import polycube
        m = polycube.read_mesh(%r)
        v = polycube.validate(m["V"], m["F"], m["seams"])
        s = polycube.solve(m["V"], m["F"], m["seams"])
        check = s.check([0.0] * v["dimension"])
        print(json.dumps({"file": polycube.__file__, "validate": v, "valid": check["valid"],
                          "nodes": len(s.node_positions), "loaded": sorted(mapped() - before)}))
    """ % (str(site), EXAMPLE))
    env = {k: v for k, v in os.environ.items() if not k.startswith(("POLYCUBE", "PYTHON"))}
    env["LD_LIBRARY_PATH"] = ""
    res = subprocess.run([sys.executable, "-I", "-c", script], capture_output=True, text=True,
                         env=env, timeout=300, cwd=str(tmp_path))
    assert res.returncode == 0, res.stdout + res.stderr
    out = json.loads(res.stdout.splitlines()[-1])
    assert out["file"].startswith(str(site)), out["file"]
    assert out["validate"]["ok"], out["validate"]["errors"]
    assert {k: out["validate"][k] for k in EXAMPLE_GRAPH} == EXAMPLE_GRAPH
    assert out["valid"] and out["nodes"] == EXAMPLE_GRAPH["nodes"]
    # What importing the module loaded: its own copies, or what the policy lets it share.
    grafted = [lib for lib in out["loaded"] if lib.startswith(str(site))]
    for lib in ("libtbb-", "libspqr-", "libcholmod-", "libalglib-", "libosdCPU-", "liblapack-"):
        assert any(os.path.basename(g).startswith(lib) for g in grafted), (lib, grafted)
    foreign = [lib for lib in out["loaded"] if lib not in grafted
               and not any(os.path.basename(lib).startswith(a) for a in allowed)]
    assert not foreign, foreign


def test_packaged_addon_loads_module_from_wheel(built, tmp_path):
    pkg = tmp_path / "addons" / "polycube_shape_space"
    site = tmp_path / "site"
    with zipfile.ZipFile(built["zip"]) as z:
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
    env = dict(os.environ, POLYCUBE_BUILD_DIR=str(tmp_path / "none"), LD_LIBRARY_PATH="")
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, timeout=120, cwd=str(tmp_path))
    assert "WHEEL-OK" in res.stdout, res.stdout + res.stderr


def test_blender_installs_the_extension_zip(built, tmp_path):
    """Blender's own installer, in a fresh user directory: unpacks the zip, installs the wheel
    into the extensions' own site-packages, enables the add-on; then the whole workflow on the
    example through the operators only, as a user clicks them: import, validate, generate,
    parameterize, quad mesh, hex mesh (a coarse cell)."""
    user = tmp_path / "user"
    script = textwrap.dedent("""
        import json, os, sys
        import bpy
        r = bpy.ops.extensions.package_install_files(filepath=%r, repo="user_default",
                                                     enable_on_install=True)
        assert r == {'FINISHED'}, r
        m = sys.modules["bl_ext.user_default.polycube_shape_space"]
        pc = m.native.module()
        assert pc is not None, m.native.error()
        site = os.path.join(bpy.utils.user_resource('EXTENSIONS'), ".local")
        print("MODULE", json.dumps({"file": pc.__file__, "site": site}))
        ops = bpy.ops.polycube
        steps = [("import_obj", dict(filepath=%r)), ("validate", {}), ("generate", {}),
                 ("parameterize", {}), ("quad_mesh", {}), ("hex_mesh", {})]
        for name, kw in steps:
            if name == "hex_mesh":
                bpy.context.active_object.polycube.hex.cell_size = 0.08
            assert getattr(ops, name)(**kw) == {'FINISHED'}, name
            if name == "validate":
                p = bpy.context.active_object.polycube
                print("GRAPH", json.dumps({k: getattr(p, k) for k in %r}))
        src = bpy.context.active_object
        p = src.polycube
        print("OUTPUTS", json.dumps({
            "source": src.name, "valid": p.valid, "quads": p.quads.faces,
            "quad_jacobian": p.quads.min_scaled_jacobian, "hexes": p.hex.hexes,
            "mesh_inverted": p.mesh.inverted,
            "objects": [o.name for o in (p.polycube_object, p.mesh.object, p.quads.object,
                                         p.hex.object)]}))
    """ % (str(built["zip"]), EXAMPLE, sorted(EXAMPLE_GRAPH)))
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user), HOME=str(tmp_path / "home"),
               POLYCUBE_BUILD_DIR=str(tmp_path / "none"), LD_LIBRARY_PATH="")
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, timeout=600, cwd=str(tmp_path))
    lines = {line.split(" ", 1)[0]: json.loads(line.split(" ", 1)[1])
             for line in res.stdout.splitlines() if line.split(" ", 1)[0] in
             ("MODULE", "GRAPH", "OUTPUTS")}
    assert set(lines) == {"MODULE", "GRAPH", "OUTPUTS"}, res.stdout + res.stderr
    # The module of the extension's wheel, in the fresh user directory: not the build's.
    module = lines["MODULE"]
    assert module["site"].startswith(str(user)), module
    assert module["file"].startswith(module["site"] + os.sep), module
    assert not module["file"].startswith(os.path.dirname(BUILD_DIR)), module
    assert lines["GRAPH"] == EXAMPLE_GRAPH
    out = lines["OUTPUTS"]
    assert out["source"] == "example" and out["valid"] and out["mesh_inverted"] == 0
    assert out["quads"] > 0 and out["quad_jacobian"] > 0 and out["hexes"] > 0
    assert out["objects"] == ["example_polycube", "example_polycube_mesh", "example_quads",
                              "example_hex"]
