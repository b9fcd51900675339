#!/usr/bin/env python3
"""Our quad mesh (polycube.quad_mesh: solve, integer polycube, polycube mesh, OpenSubdiv,
pull-back) against Blender's QuadriFlow (bpy.ops.object.quadriflow_remesh) at the same face
count, in one headless Blender process, on examples/example.obj and random deformed polycubes.
Both meshes' figures come from the same code (polycube.quad_quality); times exclude it.
Prints a Markdown table; --render writes the example's two meshes side by side (Workbench).

    .venv/bin/python bench/blender_quad_compare.py [--level 1] [--faces N]
        [--render examples/images/quads.png] [--json out.json]
"""

import argparse
import os
import sys
import time

import numpy as np

import blender_env

ROOT = blender_env.ROOT


def quadriflow(bpy, V, F, faces):
    """QuadriFlow on a fresh object; returns (V, Q, ms). Non-quad faces are dropped (counted)."""
    obj = blender_env.mesh_object(bpy, "quadriflow", V, F)
    for o in bpy.context.scene.objects:
        o.select_set(o == obj)
    bpy.context.view_layer.objects.active = obj
    t = time.perf_counter()
    assert bpy.ops.object.quadriflow_remesh(target_faces=int(faces), seed=0) == {'FINISHED'}
    ms = (time.perf_counter() - t) * 1e3
    me = obj.data
    QV = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", QV)
    sizes = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_total", sizes)
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", loops)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    quads = starts[sizes == 4]
    Q = np.stack([loops[quads + k] for k in range(4)], axis=1) if len(quads) else np.zeros((0, 4), np.int32)
    world = np.array(obj.matrix_world)
    QV = QV.reshape(-1, 3) @ world[:3, :3].T + world[:3, 3]
    return obj, QV, Q, ms, int((sizes != 4).sum())


def row(name, method, ms, q, extra=""):
    return ("| %s | %s | %.0f | %d | %d | %.3f | %.3f | %.4f | %s |" %
            (name, method, ms, q["faces"], q["irregular"], q["min_scaled_jacobian"],
             q["mean_scaled_jacobian"], q["hausdorff"], extra))


def compare(bpy, polycube, name, V, F, S, args):
    """Figures of both methods; also our result and QuadriFlow's object (the caller removes it)."""
    kw = dict(level=args.level)
    if args.faces:
        kw["faces"] = args.faces
    else:
        kw["size"] = args.size
    ours = polycube.quad_mesh(V, F, S, **kw)
    ours_ms = ours["time_ms"]["total"] - ours["time_ms"]["quality"]
    qobj, QV, QQ, qf_ms, non_quads = quadriflow(bpy, V, F, len(ours["Q"]))
    qf = polycube.quad_quality(QV, QQ, V, F)
    result = dict(mesh=name, corners=ours["corners"], ours_ms=ours_ms, quadriflow_ms=qf_ms,
                  speedup=qf_ms / ours_ms, ours={k: ours[k] for k in qf}, quadriflow=qf,
                  quadriflow_non_quads=non_quads, stages={k: v for k, v in ours["time_ms"].items()})
    return result, ours, qobj


# ------------------------------------------------------------------------------------ render

def material(bpy, name, rgba):
    m = bpy.data.materials.new(name)
    m.diffuse_color = rgba
    return m


def dressed(bpy, obj, rgba, wire):
    """Solid faces plus their edges as thin dark geometry (Workbench draws no overlays)."""
    obj.data.materials.append(material(bpy, obj.name + " faces", rgba))
    obj.data.materials.append(material(bpy, obj.name + " wire", (0.05, 0.05, 0.07, 1)))
    mod = obj.modifiers.new("wire", 'WIREFRAME')
    mod.thickness = wire
    mod.use_replace = False
    mod.use_even_offset = True
    mod.material_offset = 1


def label(bpy, scene, cam, obj, text, size):
    """Text under the object, facing the camera."""
    from mathutils import Matrix, Vector
    curve = bpy.data.curves.new(obj.name + " label", 'FONT')
    curve.body, curve.size, curve.align_x = text, size, 'CENTER'
    curve.materials.append(material(bpy, obj.name + " label", (0.1, 0.1, 0.12, 1)))
    t = bpy.data.objects.new(obj.name + " label", curve)
    scene.collection.objects.link(t)
    inv = cam.matrix_world.inverted()
    box = [inv @ (obj.matrix_world @ Vector(c)) for c in obj.bound_box]
    x = (max(p.x for p in box) + min(p.x for p in box)) / 2
    y, z = min(p.y for p in box) - 2 * size, max(p.z for p in box)
    t.matrix_world = cam.matrix_world @ Matrix.Translation((x, y, z))
    return t


def render(bpy, path, V, ours, qobj, qf, resolution=(1800, 900)):
    from mathutils import Matrix, Vector
    scene = bpy.context.scene
    diag = float(np.linalg.norm(V.max(0) - V.min(0)))
    ours_obj = blender_env.mesh_object(bpy, "ours", ours["V"], ours["Q"])
    dressed(bpy, ours_obj, (0.66, 0.78, 1.0, 1), 0.0012 * diag)
    dressed(bpy, qobj, (1.0, 0.76, 0.6, 1), 0.0012 * diag)
    view = Vector((0.55, -1.0, 0.65)).normalized()
    right = (-view).cross(Vector((0, 0, 1))).normalized()
    corners = [Vector(c) for c in ours_obj.bound_box]
    width = max(c.dot(right) for c in corners) - min(c.dot(right) for c in corners)
    qobj.matrix_world = Matrix.Translation(right * 1.1 * width)
    bpy.context.view_layer.update()
    pts = [o.matrix_world @ Vector(c) for o in (ours_obj, qobj) for c in o.bound_box]
    cam, radius = blender_env.ortho_camera(bpy, scene, pts, view)
    labels = [label(bpy, scene, cam, obj, "%s: %d quads, %d irregular" % (name, q["faces"], q["irregular"]),
                    0.018 * radius)
              for obj, name, q in ((ours_obj, "polycube + OpenSubdiv", ours), (qobj, "QuadriFlow", qf))]
    bpy.context.view_layer.update()
    pts += [t.matrix_world @ Vector(c) for t in labels for c in t.bound_box]
    blender_env.fit_view(cam, pts, resolution, 1.08)
    shading = blender_env.workbench(bpy, scene, resolution)
    shading.studio_light = 'outdoor.sl'
    blender_env.render_png(bpy, scene, path)


# -------------------------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--level", type=int, default=1)
    ap.add_argument("--size", type=float, default=0.02, help="cell size (fraction of the diagonal)")
    ap.add_argument("--faces", type=int, default=0, help="target quad count instead of --size")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--render", default="", help="PNG of the example: ours left, QuadriFlow right")
    ap.add_argument("--render-size", type=float, default=0.045, help="cell size of the rendered meshes")
    ap.add_argument("--json", default="")
    args = blender_env.parse_args(ap)
    import bpy
    import polycube

    bpy.ops.wm.read_homefile(use_empty=True)
    results = []
    m = polycube.read_mesh(os.path.join(ROOT, "examples", "example.obj"))
    V, F, S = m["V"], m["F"], m["seams"]
    res, _, qobj = compare(bpy, polycube, "example.obj", V, F, S, args)
    results.append(res)
    bpy.data.objects.remove(qobj)
    if args.render:
        # Coarser than the table, so that the cells can be seen.
        args_render = argparse.Namespace(**dict(vars(args), size=args.render_size, faces=0))
        shown, ours, qobj = compare(bpy, polycube, "example.obj", V, F, S, args_render)
        render(bpy, args.render, V, ours, qobj, shown["quadriflow"])
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for k, seed in enumerate(args.seeds):
        genus = k % 4
        r = polycube.random_polycube(seed=seed, genus=genus, boxes=2, target_triangles=8000,
                                     smooth=0.3, bend=0.3, noise=0.1)
        res, _, qobj = compare(bpy, polycube, "random g%d s%d" % (genus, seed), r["V"], r["F"], r["seams"], args)
        bpy.data.objects.remove(qobj)
        results.append(res)

    print("| mesh | method | time (ms) | faces | irregular | min SJ | mean SJ | Hausdorff | |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for res in results:
        print(row(res["mesh"], "polycube (ours)", res["ours_ms"], res["ours"],
                  "%d polycube corners" % res["corners"]))
        print(row(res["mesh"], "QuadriFlow", res["quadriflow_ms"], res["quadriflow"],
                  "%.1fx our time" % res["speedup"]))
    blender_env.write_json(args.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
