#!/usr/bin/env python3
"""Build the Blender extension zip of the add-on with the native module as a platform wheel.

    python addon/build_extension.py --build-dir build --out dist/

Produces dist/polycube_shape_space-<version>.zip holding blender_manifest.toml, the add-on
package (at the zip root, as Blender 4.2+ expects) and
wheels/polycube-<version>-cp311-cp311-linux_x86_64.whl, a wheel made of the built
build/python/polycube*.so with METADATA, WHEEL and RECORD written here (standard library only).
"""

import argparse
import base64
import glob
import hashlib
import os
import re
import sys
import tomllib
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE_FILES = ("__init__.py", "native.py", "properties.py", "state.py", "writers.py", "jobs.py",
                 "operator_base.py", "operators.py", "mesher_operators.py", "panels.py",
                 "mesh_io.py", "hex_io.py")
PY_TAG = "cp311"
PLATFORM = "linux_x86_64"


def _record_hash(data):
    digest = hashlib.sha256(data).digest()
    return "sha256=" + base64.urlsafe_b64encode(digest).rstrip(b"=").decode()


def build_wheel(so_path, version, out_dir):
    """A wheel (zip) with the extension module at its root."""
    name = "polycube-%s-%s-%s-%s.whl" % (version, PY_TAG, PY_TAG, PLATFORM)
    dist_info = "polycube-%s.dist-info" % version
    with open(so_path, "rb") as f:
        so = f.read()
    files = {
        os.path.basename(so_path): so,
        dist_info + "/METADATA": (
            "Metadata-Version: 2.1\nName: polycube\nVersion: %s\n"
            "Summary: Polycube Shape Space native solver (pybind11)\n"
            "Requires-Python: ==3.11.*\nRequires-Dist: numpy\n" % version).encode(),
        dist_info + "/WHEEL": (
            "Wheel-Version: 1.0\nGenerator: polycube_shape_space build_extension.py\n"
            "Root-Is-Purelib: false\nTag: %s-%s-%s\n" % (PY_TAG, PY_TAG, PLATFORM)).encode(),
    }
    record = "".join("%s,%s,%d\n" % (p, _record_hash(d), len(d)) for p, d in files.items())
    record += dist_info + "/RECORD,,\n"
    files[dist_info + "/RECORD"] = record.encode()
    path = os.path.join(out_dir, name)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for p, d in files.items():
            info = zipfile.ZipInfo(p, date_time=(2024, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if p.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, d)
    return path


def find_module(build_dir):
    cands = sorted(glob.glob(os.path.join(build_dir, "python", "polycube*.so")) +
                   glob.glob(os.path.join(build_dir, "polycube*.so")))
    cands = [c for c in cands if "cpython-311" in os.path.basename(c)] or cands
    if not cands:
        raise SystemExit("build_extension: no polycube*.so in %s/python (build it first: "
                         "bash .ci/setup)" % build_dir)
    return cands[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default="build", help="CMake build directory")
    ap.add_argument("--out", default="dist", help="output directory")
    args = ap.parse_args(argv)
    with open(os.path.join(HERE, "blender_manifest.toml"), "rb") as f:
        manifest_text = f.read().decode()
    manifest = tomllib.loads(manifest_text)
    version = manifest["version"]
    os.makedirs(args.out, exist_ok=True)
    wheel = build_wheel(find_module(args.build_dir), version, args.out)
    wheel_rel = "./wheels/" + os.path.basename(wheel)
    if manifest.get("wheels") != [wheel_rel]:
        manifest_text = re.sub(r"(?m)^wheels\s*=.*$", 'wheels = ["%s"]' % wheel_rel,
                               manifest_text)
    zpath = os.path.join(args.out, "%s-%s.zip" % (manifest["id"], version))
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("blender_manifest.toml", manifest_text)
        for name in PACKAGE_FILES:
            z.write(os.path.join(HERE, name), name)
        z.write(wheel, wheel_rel[2:])
    os.remove(wheel)
    print(zpath)
    return 0


if __name__ == "__main__":
    sys.exit(main())
