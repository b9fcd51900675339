"""Renders examples/images/proposals.png: three closed meshes of Debian's libcgal-demo with the
automatic layout proposal (triangles coloured by chart label, seams dark) and, beside each, the
polycube solve() gives for those seams, placed by its frame (world = scale * R * local + t).

    POLYCUBE_BUILD_DIR=build .venv/bin/python bench/render_proposals.py [--out PNG] [--meshes ...]

bpy (5.x, as a module) renders with Workbench, headless.
"""
import argparse
import os
import sys
import tarfile
import tempfile

import numpy as np

import blender_env

ROOT = blender_env.ROOT
ARCHIVES = ["/usr/share/doc/libcgal-demo/data.tar.gz", "/usr/share/doc/libcgal-dev/data.tar.gz",
            "/usr/share/doc/libcgal-demo/examples/data.tar.gz"]

# Label 2 * axis + (1 if -axis): X red, Y green, Z blue; the negative side darker.
LABEL_RGBA = [(0.90, 0.25, 0.22, 1), (0.60, 0.12, 0.10, 1),
              (0.35, 0.80, 0.30, 1), (0.16, 0.50, 0.14, 1),
              (0.30, 0.45, 0.95, 1), (0.14, 0.22, 0.62, 1)]
SEAM_RGBA = (0.04, 0.04, 0.05, 1)


# ------------------------------------------------------------------------------------- input

def read_cgal_off(polycube, name):
    """data/meshes/<name>.off from the CGAL archive, read by the module (polygons fanned)."""
    archive = next((a for a in ARCHIVES if os.path.exists(a)), None)
    if archive is None:
        sys.exit("libcgal-demo is not installed (.ci/setup installs it)")
    with tempfile.TemporaryDirectory() as tmp, tarfile.open(archive) as tar:
        tar.extract("data/meshes/%s.off" % name, tmp)
        m = polycube.read_mesh(os.path.join(tmp, "data", "meshes", name + ".off"))
    return m["V"], m["F"]


# ------------------------------------------------------------------------------------ scene

def materials(bpy, obj, colours):
    for k, rgba in enumerate(colours):
        m = bpy.data.materials.new("%s %d" % (obj.name, k))
        m.diffuse_color = rgba
        obj.data.materials.append(m)


def mesh_object(bpy, name, V, faces, face_material):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in V], [], [list(map(int, f)) for f in faces])
    me.polygons.foreach_set("material_index", np.asarray(face_material, np.int32))
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def seam_object(bpy, name, V, seams, radius):
    """Seam edges as thin tubes: Workbench draws no loose edges."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth, curve.bevel_resolution = radius, 1
    for a, b in seams:
        spline = curve.splines.new('POLY')
        spline.points.add(1)
        spline.points.foreach_set("co", [*V[a], 1.0, *V[b], 1.0])
    obj = bpy.data.objects.new(name, curve)
    bpy.context.scene.collection.objects.link(obj)
    m = bpy.data.materials.new(name)
    m.diffuse_color = SEAM_RGBA
    curve.materials.append(m)
    return obj


def polycube_object(bpy, name, s, to_view):
    """The polycube's polygons placed by its frame, each coloured by its patch's label."""
    R, scale, t = np.asarray(s.rotation), float(s.scale), np.asarray(s.translation)
    P = to_view(scale * np.asarray(s.node_positions) @ R.T + t)
    axis, sign = np.asarray(s.patch_axis), np.asarray(s.patch_sign)
    polys = [list(p) for p in s.polygons]
    patch = np.asarray(s.polygon_patch)
    label = 2 * axis[patch] + (sign[patch] < 0)
    obj = mesh_object(bpy, name, P, polys, label)
    materials(bpy, obj, LABEL_RGBA)
    return obj


def normalized(V):
    """Centred, bounding-box diagonal 1 (meshes of every size side by side)."""
    lo, hi = V.min(0), V.max(0)
    return (V - (lo + hi) / 2) / np.linalg.norm(hi - lo)


def add_pair(bpy, polycube, name, column, view_right, view_up, rotation):
    """Mesh on top, its polycube below, in column `column` of the picture."""
    V, F = read_cgal_off(polycube, name)
    p = polycube.propose(V, F)
    if not p["valid"]:
        sys.exit("%s: no valid proposal: %s" % (name, p["errors"]))
    s = polycube.solve(V, F, p["seams"])
    print("%s: %d triangles, %d charts, %d corners, polycube valid %s"
          % (name, len(F), p["charts"], p["corners"], s.valid))
    # The proposal's frame makes the polycube axis-aligned; show both in it, scaled alike.
    R = np.asarray(p["rotation"])
    lo, hi = V.min(0), V.max(0)
    centre, diag = (lo + hi) / 2, np.linalg.norm(hi - lo)
    to_view = lambda X: ((X - centre) / diag) @ R.T @ rotation.T
    mesh = mesh_object(bpy, name, to_view(V), F, p["labels"])
    materials(bpy, mesh, LABEL_RGBA)
    seams = seam_object(bpy, name + " seams", to_view(V), p["seams"], 0.0035)
    cube = polycube_object(bpy, name + " polycube", s, to_view)
    x = view_right * 1.15 * column
    for obj in (mesh, seams):
        obj.location = x + view_up * 0.58
    cube.location = x - view_up * 0.58
    s_valid = "valid polycube" if s.valid else "polycube with defects"
    return "%s: %d tris, %d charts, %s" % (name, len(F), p["charts"], s_valid)


def render(bpy, path, captions, view, resolution):
    from mathutils import Vector
    scene = bpy.context.scene
    bpy.context.view_layer.update()
    pts = [o.matrix_world @ Vector(c) for o in scene.objects for c in o.bound_box]
    cam, radius = blender_env.ortho_camera(bpy, scene, pts, view)
    blender_env.fit_view(cam, pts, resolution, 1.06)
    shading = blender_env.workbench(bpy, scene, resolution, background=(0.96, 0.96, 0.97))
    # Light turned towards the camera, so that +X faces (the right sides) are not in shadow.
    shading.use_world_space_lighting = True
    shading.studiolight_rotate_z = -0.9
    blender_env.render_png(bpy, scene, path)
    print("\n".join(captions))
    print("wrote", path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", nargs="+", default=["fandisk", "bunny00", "eight"])
    ap.add_argument("--out", default=os.path.join(ROOT, "examples", "images", "proposals.png"))
    args = blender_env.parse_args(ap)
    import bpy
    import polycube
    from mathutils import Vector
    bpy.ops.wm.read_factory_settings(use_empty=True)
    view = Vector((0.5, -1.0, 0.6)).normalized()
    right = (-view).cross(Vector((0, 0, 1))).normalized()
    up = right.cross(-view).normalized()
    # Shown in the proposal's frame, turned so that its axes face the camera alike.
    rotation = np.eye(3)
    captions = [add_pair(bpy, polycube, name, k, right, up, rotation)
                for k, name in enumerate(args.meshes)]
    render(bpy, args.out, captions, view, (1600, 900))


if __name__ == "__main__":
    main()
