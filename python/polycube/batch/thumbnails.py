"""Thumbnails of the polycube and the quads of each mesh, rendered headless by Blender as a
Python module (bpy, Workbench) in a separate process: `render()` here, the renderer below
`__main__` (run by file, so that process imports bpy and nothing of polycube)."""

import json
import os
import subprocess
import sys
import tempfile

SIZE = 200   # pixels, square
THUMBNAILS = {"polycube.obj": "polycube.png", "quads.obj": "quads.png"}


def render(folders, python=None, timeout=600):
    """Renders the PNGs missing beside polycube.obj / quads.obj in the folders. Returns '' or
    why none could be rendered (bpy missing, the renderer failed)."""
    jobs = [(os.path.join(d, obj), os.path.join(d, png)) for d in folders
            for obj, png in THUMBNAILS.items()
            if os.path.exists(os.path.join(d, obj)) and not os.path.exists(os.path.join(d, png))]
    if not jobs:
        return ""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(jobs, f)
    try:
        res = subprocess.run([python or sys.executable, os.path.abspath(__file__), f.name],
                             capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return "the renderer did not finish: %s" % exc
    finally:
        os.remove(f.name)
    if res.returncode != 0:
        lines = [x for x in (res.stderr or res.stdout).splitlines() if x.strip()]
        return "the renderer failed: %s" % (lines[-1] if lines else "exit %d" % res.returncode)
    return ""


# --- the renderer, in the bpy process -----------------------------------------------------

AXIS_COLOURS = [(0.85, 0.25, 0.22, 1), (0.30, 0.70, 0.30, 1), (0.25, 0.45, 0.85, 1)]


def _material(bpy, name, colour):
    m = bpy.data.materials.new(name)
    m.diffuse_color = colour
    return m


def _scene(bpy):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.display.shading.light = 'STUDIO'
    scene.display.shading.color_type = 'MATERIAL'
    scene.display.render_aa = '8'
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = 'Standard'
    scene.world = bpy.data.worlds.new("World")
    scene.world.color = (1, 1, 1)
    return scene


def _frame(bpy, scene, obj):
    from mathutils import Vector
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    centre, radius = (lo + hi) / 2, max((hi - lo).length / 2, 1e-9)
    view = Vector((1.0, -1.3, 0.9)).normalized()
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = 2.1 * radius
    cam.location = centre + view * radius * 4
    cam.rotation_euler = (-view).to_track_quat('-Z', 'Y').to_euler()
    cam.data.clip_end = radius * 10


def _polycube(bpy, obj, obj_path):
    """Faces coloured by their axis in the polycube's frame (X red, Y green, Z blue, as in
    Blender): the normal turned back by the solve's rotation (solve.json beside the OBJ)."""
    from mathutils import Matrix
    rotation = Matrix.Identity(3)
    solve = os.path.join(os.path.dirname(obj_path), "solve.json")
    if os.path.exists(solve):
        with open(solve) as f:
            rotation = Matrix(json.load(f)["rotation"])
    for c in AXIS_COLOURS:
        obj.data.materials.append(_material(bpy, "axis", c))
    for p in obj.data.polygons:
        n = rotation.transposed() @ p.normal
        p.material_index = max(range(3), key=lambda i: abs(n[i]))


def _quads(bpy, obj):
    """Grey faces under a dark wire along their edges."""
    obj.data.materials.append(_material(bpy, "face", (0.8, 0.8, 0.8, 1)))
    wire = obj.copy()
    wire.data = obj.data.copy()
    wire.data.materials.clear()
    wire.data.materials.append(_material(bpy, "wire", (0.1, 0.1, 0.12, 1)))
    bpy.context.scene.collection.objects.link(wire)
    me = obj.data
    mean = sum((me.vertices[e.vertices[0]].co - me.vertices[e.vertices[1]].co).length
               for e in me.edges) / max(len(me.edges), 1)
    mod = wire.modifiers.new("wire", 'WIREFRAME')
    mod.thickness = 0.12 * mean
    mod.use_even_offset = False


def main(jobs_file):
    import bpy
    with open(jobs_file) as f:
        jobs = json.load(f)
    for obj_path, png in jobs:
        scene = _scene(bpy)
        bpy.ops.wm.obj_import(filepath=obj_path, forward_axis='Y', up_axis='Z')   # as written
        obj = next(o for o in scene.objects if o.type == 'MESH')
        if obj_path.endswith("quads.obj"):
            _quads(bpy, obj)
        else:
            _polycube(bpy, obj, obj_path)
        _frame(bpy, scene, obj)
        scene.render.filepath = png + ".tmp.png"
        scene.render.image_settings.file_format = 'PNG'
        bpy.ops.render.render(write_still=True)
        os.replace(png + ".tmp.png", png)


if __name__ == "__main__":
    main(sys.argv[1])
