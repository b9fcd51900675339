#!/usr/bin/env python3
"""Headless demo of the Blender add-on (bpy as a Python module):

    .venv/bin/python examples/demo.py --out out/

Imports examples/example.obj with File > Import > Polycube OBJ (mesh + `l` seam elements),
validates the graph, generates the polycube, moves a slider and resets it, makes the polycube
mesh (bijective map with its UV map) and the quad mesh, saves out/demo.blend, renders
out/demo.png (Workbench: the mesh coloured by patch axis with its seams drawn, the polycube
beside it where the add-on places it, in its collection "Polycube") and writes
out/summary.json.
"""

import argparse
import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def setup_paths(build_dir):
    d = tempfile.mkdtemp(prefix="polycube_demo_")
    os.symlink(os.path.join(ROOT, "addon"), os.path.join(d, "polycube_shape_space"))
    sys.path.insert(0, d)
    # POLYCUBE_BUILD_DIR / --build-dir: the dir holding the package polycube or the CMake build dir.
    for d in (os.path.join(build_dir, "python"), build_dir):
        if os.path.isdir(d):
            sys.path.insert(0, d)


def material(bpy, name, color, roughness=0.5):
    m = bpy.data.materials.new(name)
    m.diffuse_color = color
    m.roughness = roughness
    return m


def seam_curves(bpy, np, src, radius):
    """A curve object tracing the seam edges (render-only helper of the demo)."""
    me = src.data
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    cu = bpy.data.curves.new(src.name + "_seams", 'CURVE')
    cu.dimensions = '3D'
    cu.bevel_depth = radius
    cu.bevel_resolution = 2
    for a, b in e.reshape(-1, 2)[seam]:
        sp = cu.splines.new('POLY')
        sp.points.add(1)
        sp.points[0].co = (*co[a], 1.0)
        sp.points[1].co = (*co[b], 1.0)
    obj = bpy.data.objects.new(src.name + "_seams", cu)
    bpy.context.scene.collection.objects.link(obj)
    obj.matrix_world = src.matrix_world.copy()
    return obj


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "out"))
    ap.add_argument("--example", default=os.path.join(HERE, "example.obj"))
    ap.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))
    ap.add_argument("--resolution", type=int, nargs=2, default=(1600, 900))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    setup_paths(args.build_dir)

    import bpy
    import addon_utils
    import numpy as np
    from mathutils import Vector

    bpy.ops.wm.read_homefile(use_empty=True)
    addon_utils.enable("polycube_shape_space", default_set=True, handle_error=None)
    from polycube_shape_space import native
    if native.module() is None:
        print("demo: " + native.error(), file=sys.stderr)
        return 1
    from polycube_shape_space import state

    if bpy.ops.polycube.import_obj(filepath=os.path.abspath(args.example)) != {'FINISHED'}:
        print("demo: cannot import %s" % args.example, file=sys.stderr)
        return 1
    src = bpy.context.active_object
    V = np.empty(len(src.data.vertices) * 3)
    src.data.vertices.foreach_get("co", V)
    V = V.reshape(-1, 3)
    summary = {"example": os.path.relpath(args.example, ROOT), "vertices": len(V),
               "triangles": len(src.data.polygons),
               "seam_edges": sum(e.use_seam for e in src.data.edges)}

    t = time.perf_counter()
    res = bpy.ops.polycube.validate()
    summary["validate_ms"] = (time.perf_counter() - t) * 1e3
    s = src.polycube
    if res != {'FINISHED'}:
        print("demo: invalid graph: %s" % [p.message for p in s.problems], file=sys.stderr)
        return 1
    t = time.perf_counter()
    res = bpy.ops.polycube.generate()
    summary["generate_ms"] = (time.perf_counter() - t) * 1e3
    if res != {'FINISHED'}:
        print("demo: generate failed: %s" % s.status, file=sys.stderr)
        return 1
    pcobj = s.polycube_object
    sol = state.get_solution(src)[0]["solution"]

    # Fit of the polycube corners to the node vertices, in the source's coordinates (the
    # polycube object stands beside the source: its frame without the shift).
    P = np.empty(len(pcobj.data.vertices) * 3)
    pcobj.data.vertices.foreach_get("co", P)
    Mf = np.asarray(sol.frame_matrix)
    P = P.reshape(-1, 3) @ Mf[:3, :3].T + Mf[:3, 3]
    Vs = V[np.asarray(sol.node_vertices)]
    diag = float(np.linalg.norm(np.ptp(V, axis=0)))
    summary.update({k: getattr(s, k) for k in ("nodes", "arcs", "patches", "genus",
                                               "inner_loops", "dimension", "valid")})
    summary["energy"] = s.energy
    summary["polycube_object"] = pcobj.name
    summary["polycube_faces"] = len(pcobj.data.polygons)
    summary["node_rms_distance_rel"] = float(
        np.sqrt(((P - Vs) ** 2).sum(1).mean()) / diag)
    summary["free_patches"] = [int(p) for p in sol.free_patches]
    summary["time_ms"] = {k: float(v) for k, v in dict(sol.time_ms).items()}

    # Slider round trip: move one basis vector, time the live update, reset.
    t = time.perf_counter()
    s.coefficients[0].value = 0.02
    summary["slider_update_ms"] = (time.perf_counter() - t) * 1e3
    bpy.ops.polycube.reset_sliders()

    # The rest of the pipeline: the polycube mesh (bijective map with UVs) and the quad mesh.
    for name, op in (("parameterize", bpy.ops.polycube.parameterize),
                     ("quad_mesh", bpy.ops.polycube.quad_mesh)):
        bpy.context.view_layer.objects.active = src
        t = time.perf_counter()
        if op() != {'FINISHED'}:
            print("demo: %s failed: %s" % (name, s.status), file=sys.stderr)
            return 1
        summary[name + "_ms"] = (time.perf_counter() - t) * 1e3
    summary["polycube_mesh"] = {k: getattr(s.mesh, k) for k in (
        "inverted", "degenerate", "split_vertices", "dirichlet_mean", "area_ratio_mean")}
    summary["quads"] = {k: getattr(s.quads, k) for k in (
        "faces", "irregular", "min_scaled_jacobian")}
    for obj in (s.mesh.object, s.quads.object):
        obj.hide_render = True

    # ------------------------------------------------------------------ scene for the render
    scene = bpy.context.scene
    face_patch = np.asarray(sol.face_patch)
    axis_of_tri = np.asarray(sol.patch_axis)[face_patch]
    pale = [(1.0, 0.66, 0.62, 1), (0.70, 0.95, 0.66, 1), (0.66, 0.78, 1.0, 1)]
    display = src.copy()
    display.data = src.data.copy()
    display.name = "example_patches"
    scene.collection.objects.link(display)
    for i in range(3):
        display.data.materials.append(material(bpy, "patch %s" % "XYZ"[i], pale[i]))
    display.data.polygons.foreach_set("material_index", axis_of_tri.astype(np.int32))
    display.data.shade_smooth()
    display.data.update()
    src.hide_render = True
    seams = seam_curves(bpy, np, src, radius=0.0035 * diag)
    seams.data.materials.append(material(bpy, "seams", (0.04, 0.04, 0.05, 1)))

    # Side by side as the add-on placed them: the polycube beside the mesh along x, seen from
    # the front (-y) so that x runs across the picture.
    view = Vector((0.35, -1.0, 0.6)).normalized()
    bpy.context.view_layer.update()
    pts = [o.matrix_world @ Vector(c) for o in (display, pcobj) for c in o.bound_box]
    lo = Vector([min(p[i] for p in pts) for i in range(3)])
    hi = Vector([max(p[i] for p in pts) for i in range(3)])
    center = (lo + hi) / 2
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.data.type = 'ORTHO'
    radius = (hi - lo).length
    cam.location = center + view * radius * 2
    cam.rotation_euler = (-view).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.view_layer.update()
    inv = cam.matrix_world.inverted()
    proj = [inv @ p for p in pts]
    aspect = args.resolution[0] / args.resolution[1]
    ext_x = max(p.x for p in proj) - min(p.x for p in proj)
    ext_y = max(p.y for p in proj) - min(p.y for p in proj)
    cam.data.ortho_scale = 1.12 * max(ext_x, ext_y * aspect)
    cx = (max(p.x for p in proj) + min(p.x for p in proj)) / 2
    cy = (max(p.y for p in proj) + min(p.y for p in proj)) / 2
    cam.data.shift_x = cx / cam.data.ortho_scale
    cam.data.shift_y = cy / cam.data.ortho_scale
    cam.data.clip_end = radius * 10

    scene.render.engine = 'BLENDER_WORKBENCH'
    shading = scene.display.shading
    shading.light = 'STUDIO'
    shading.studio_light = os.environ.get('DEMO_STUDIO_LIGHT', 'outdoor.sl')
    shading.color_type = 'MATERIAL'
    shading.show_cavity = True
    shading.cavity_type = 'WORLD'
    shading.show_object_outline = True
    shading.show_specular_highlight = True
    scene.display.render_aa = '16'
    scene.render.resolution_x, scene.render.resolution_y = args.resolution
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = 'Standard'
    world = bpy.data.worlds.new("World")
    world.color = (0.92, 0.92, 0.94)
    scene.world = world
    png = os.path.join(args.out, "demo.png")
    scene.render.filepath = png
    scene.render.image_settings.file_format = 'PNG'

    blend = os.path.abspath(os.path.join(args.out, "demo.blend"))
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    t = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    summary["render_ms"] = (time.perf_counter() - t) * 1e3
    summary["blend"] = os.path.relpath(blend, os.getcwd())
    summary["png"] = os.path.relpath(png, os.getcwd())
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps({k: summary[k] for k in ("nodes", "arcs", "patches", "genus",
                                              "inner_loops", "dimension", "valid")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
