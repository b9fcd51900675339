#!/usr/bin/env python3
"""Build the Blender extension zip of the add-on with the native module as a manylinux wheel.

    python addon/build_extension.py --build-dir build --out dist/

1. The wheel: scikit-build-core (pyproject.toml) builds the CMake target polycube_py in the
   configured tree --build-dir, so an up-to-date build/ compiles nothing again; its POLYCUBE_*
   options and build type are passed back unchanged, so the tests' tree stays as it was.
2. `auditwheel repair` copies the shared libraries the module links (TBB, SuiteSparse, ALGLIB,
   OpenSubdiv, LAPACK, libgfortran, ...) into the wheel under hashed names and retags it
   manylinux_2_X; dist/polycube-<version>-cp311-cp311-manylinux_2_X_x86_64.whl.
3. dist/polycube_shape_space-<version>.zip: blender_manifest.toml naming that wheel, every
   Python file of the add-on package at the zip root (as Blender 4.2+ expects) and wheels/.

Needs the venv's scikit-build-core, pybind11, auditwheel and patchelf (.ci/requirements.txt).
"""

import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile
import tomllib
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# Files of addon/ that are not part of the installed package (the manifest's paths_exclude_pattern).
NOT_PACKAGED = {"build_extension.py"}


def cmake_cache(build_dir):
    path = os.path.join(build_dir, "CMakeCache.txt")
    if not os.path.exists(path):
        raise SystemExit("build_extension: %s is not a configured CMake tree (run bash .ci/setup)"
                         % build_dir)
    cache = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"^([A-Za-z_][A-Za-z0-9_]*):[A-Z]+=(.*)$", line.rstrip("\n"))
            if m:
                cache[m.group(1)] = m.group(2)
    if os.path.realpath(cache.get("CMAKE_HOME_DIRECTORY", "")) != os.path.realpath(ROOT):
        raise SystemExit("build_extension: %s was configured for another source tree (%s)"
                         % (build_dir, cache.get("CMAKE_HOME_DIRECTORY")))
    return cache


def build_wheel(build_dir, out_dir):
    """The raw linux_x86_64 wheel from scikit-build-core, built in build_dir."""
    cache = cmake_cache(build_dir)
    settings = ["build-dir=" + os.path.abspath(build_dir),
                "cmake.build-type=" + (cache.get("CMAKE_BUILD_TYPE") or "Release")]
    settings += ["cmake.define.%s=%s" % (k, v) for k, v in sorted(cache.items())
                 if k.startswith("POLYCUBE_")]
    cmd = [sys.executable, "-m", "pip", "wheel", ROOT, "--no-build-isolation", "--no-deps",
           "--disable-pip-version-check", "-q", "-w", out_dir]
    for s in settings:
        cmd += ["--config-settings", s]
    # scikit-build-core would pick Ninja when it is installed; the tree keeps its generator.
    env = dict(os.environ, CMAKE_GENERATOR=cache.get("CMAKE_GENERATOR", "Unix Makefiles"))
    subprocess.run(cmd, check=True, env=env)
    wheels = glob.glob(os.path.join(out_dir, "polycube-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def repair_wheel(wheel, out_dir):
    """auditwheel repair into out_dir; returns the manylinux wheel's path."""
    # patchelf and auditwheel live next to this interpreter, maybe not on PATH.
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    subprocess.run([sys.executable, "-m", "auditwheel", "repair", wheel, "-w", out_dir],
                   check=True, env=env)
    fixed = glob.glob(os.path.join(out_dir, "polycube-*manylinux*.whl"))
    if len(fixed) != 1:
        raise SystemExit("build_extension: auditwheel wrote no single manylinux wheel: %s" % fixed)
    return fixed[0]


def package_files():
    """Every file of the add-on package, relative to addon/."""
    out = []
    for d, dirs, files in os.walk(HERE):
        dirs[:] = sorted(x for x in dirs if x != "__pycache__")
        for f in sorted(files):
            rel = os.path.relpath(os.path.join(d, f), HERE)
            if f.endswith(".py") and rel not in NOT_PACKAGED:
                out.append(rel)
    return out


def manifest_with_wheel(text, wheel_rel):
    """The manifest text with `wheels = [wheel_rel]` after `platforms` (top-level keys precede
    the tables)."""
    if re.search(r"(?m)^wheels\s*=", text):
        raise SystemExit("build_extension: addon/blender_manifest.toml must not list wheels; "
                         "they are written here")
    text, n = re.subn(r"(?m)^(platforms\s*=.*)$", r'\1\nwheels = ["%s"]' % wheel_rel, text)
    assert n == 1, "no platforms line in the manifest"
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default="build", help="configured CMake build directory")
    ap.add_argument("--out", default="dist", help="output directory")
    args = ap.parse_args(argv)
    with open(os.path.join(HERE, "blender_manifest.toml"), "rb") as f:
        manifest_text = f.read().decode()
    manifest = tomllib.loads(manifest_text)
    version = manifest["version"]
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=args.out) as tmp:
        raw = build_wheel(args.build_dir, os.path.join(tmp, "raw"))
        if not os.path.basename(raw).startswith("polycube-%s-" % version):
            raise SystemExit("build_extension: wheel %s is not version %s" % (raw, version))
        fixed = repair_wheel(raw, os.path.join(tmp, "fixed"))
        for old in glob.glob(os.path.join(args.out, "polycube-*.whl")):
            os.remove(old)
        wheel = os.path.join(args.out, os.path.basename(fixed))
        os.replace(fixed, wheel)
    wheel_rel = "./wheels/" + os.path.basename(wheel)
    zpath = os.path.join(args.out, "%s-%s.zip" % (manifest["id"], version))
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("blender_manifest.toml", manifest_with_wheel(manifest_text, wheel_rel))
        for rel in package_files():
            z.write(os.path.join(HERE, rel), rel.replace(os.sep, "/"))
        z.write(wheel, wheel_rel[2:])
    print(zpath)
    print(wheel)
    return 0


if __name__ == "__main__":
    sys.exit(main())
