#!/usr/bin/env python3
"""Make examples/example.blend: examples/example.obj read by File > Import > Polycube OBJ, so
its layout graph is marked as seams, ready for the Polycube tab of the sidebar.

    .venv/bin/python examples/make_example_blend.py [--build-dir build] [--out example.blend]
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from demo import setup_paths  # noqa: E402  (the add-on and the module on sys.path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--example", default=os.path.join(HERE, "example.obj"))
    ap.add_argument("--out", default=os.path.join(HERE, "example.blend"))
    ap.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))
    args = ap.parse_args()
    setup_paths(args.build_dir)
    import bpy
    import addon_utils

    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("polycube_shape_space", default_set=True, handle_error=None)
    if bpy.ops.polycube.import_obj(filepath=args.example) != {'FINISHED'}:
        return 1
    obj = bpy.context.active_object
    obj.polycube.status = ""   # it names the path the file was imported from
    seams = sum(e.use_seam for e in obj.data.edges)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.out), compress=True,
                                relative_remap=False)
    print("%s: '%s', %d vertices, %d triangles, %d seam edges" % (
        args.out, obj.name, len(obj.data.vertices), len(obj.data.polygons), seams))
    return 0


if __name__ == "__main__":
    sys.exit(main())
