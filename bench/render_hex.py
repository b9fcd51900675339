#!/usr/bin/env python3
"""Cut-away render of a hex mesh (the example's, or any mesh's with proposed seams), faces
coloured by scaled Jacobian (red 0, yellow 0.5, green 1), headless with Workbench:

    .venv/bin/python bench/render_hex.py [--mesh PART.obj --cells 4000] [--size 0.03]
                                         [--out examples/images/hex.png]
"""

import argparse
import os
import sys

import numpy as np

import blender_env


def jacobian_colours(sj):
    """RGBA per value of the scaled Jacobian: red at 0, yellow at 0.5, green at 1."""
    t = np.clip(np.asarray(sj, dtype=np.float64), 0, 1)[:, None]
    red, yellow, green = np.array([0.85, 0.15, 0.1]), np.array([0.95, 0.85, 0.2]), np.array([0.2, 0.7, 0.3])
    rgb = np.where(t < 0.5, red + (yellow - red) * 2 * t, yellow + (green - yellow) * (2 * t - 1))
    return np.column_stack([rgb, np.ones(len(rgb))])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", help="OBJ or OFF; seams proposed when it has none (default: the example)")
    ap.add_argument("--size", type=float, default=0.03, help="cell size (fraction of the diagonal)")
    ap.add_argument("--cells", type=int, help="surface cells instead of --size")
    ap.add_argument("--keep", type=float, default=0.55, help="fraction of the depth kept by the cut")
    ap.add_argument("--out", default=os.path.join(blender_env.ROOT, "examples", "images", "hex.png"))
    args = blender_env.parse_args(ap)
    import bpy
    import polycube
    from mathutils import Vector
    from polycube_shape_space import hex_io

    bpy.ops.wm.read_homefile(use_empty=True)
    m = polycube.read_mesh(args.mesh or os.path.join(blender_env.ROOT, "examples", "example.obj"))
    V, F, S = m["V"], m["F"], m["seams"]
    if len(S) == 0:
        S = polycube.propose(V, F)["seams"]
    h = polycube.hex_mesh(V, F, S, **({"cells": args.cells} if args.cells else {"size": args.size}))
    X, H = h["V"], h["H"]
    view = np.array([0.55, -1.0, 0.65]) / np.linalg.norm([0.55, -1.0, 0.65])
    depth = X[H].mean(axis=1) @ view           # toward the camera is larger
    cut = np.quantile(depth, args.keep)
    kept = np.flatnonzero(depth <= cut)         # the half away from the camera: the cut shows
    Q, hexes = hex_io.hex_faces(H[kept])
    inside = hexes[:, 1] >= 0                   # faces between two kept hexes are hidden
    sj = hex_io.face_minimum(h["scaled_jacobian"][kept], hexes)
    obj = blender_env.mesh_object(bpy, "hexes", X, Q[~inside])
    # Colours by material: one per tenth of the scaled Jacobian.
    bins = np.minimum((np.clip(sj[~inside], 0, 1) * 10).astype(np.int32), 9)
    for b, rgba in enumerate(jacobian_colours((np.arange(10) + 0.5) / 10)):
        mat = bpy.data.materials.new("sj %.1f" % (b / 10))
        mat.diffuse_color = rgba
        obj.data.materials.append(mat)
    obj.data.polygons.foreach_set("material_index", bins)
    edges = obj.copy()                            # the hex edges, as thin tubes
    edges.data = obj.data.copy()
    edges.data.materials.clear()
    dark = bpy.data.materials.new("edges")
    dark.diffuse_color = (0.08, 0.08, 0.1, 1)
    edges.data.materials.append(dark)
    bpy.context.scene.collection.objects.link(edges)
    wire = edges.modifiers.new("wire", 'WIREFRAME')
    cell = np.linalg.norm(X[H[:, 0]] - X[H[:, 1]], axis=1).mean()
    wire.thickness = 0.12 * float(cell)

    scene = bpy.context.scene
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    centre = Vector((V.min(axis=0) + V.max(axis=0)) / 2)
    radius = float(np.linalg.norm(np.ptp(V, axis=0)))
    cam.location = centre + Vector(view) * radius * 2
    cam.rotation_euler = (-Vector(view)).to_track_quat('-Z', 'Y').to_euler()
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = 1.3 * radius
    blender_env.workbench(bpy, scene, (1400, 1000)).show_cavity = True
    blender_env.render_png(bpy, scene, args.out)
    print("hexes %d, min SJ %.3f, mean SJ %.3f -> %s" % (
        len(H), h["min_scaled_jacobian"], h["mean_scaled_jacobian"], args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
