"""What the headless-Blender benchmarks share: the add-on (as polycube_shape_space) and the
native module on sys.path (from the CMake build dir or its python/ folder) and mesh objects
from arrays."""

import json
import os
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args(parser):
    """The parser's arguments and --build-dir (the native module's folder or the CMake build
    dir), with the add-on and the native module put on sys.path."""
    parser.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))
    args = parser.parse_args()
    put_on_path(args.build_dir)
    return args


def put_on_path(build_dir):
    if os.path.isdir(os.path.join(build_dir, "python")):   # the CMake build dir
        build_dir = os.path.join(build_dir, "python")
    d = tempfile.mkdtemp(prefix="polycube_bench_")
    os.symlink(os.path.join(ROOT, "addon"), os.path.join(d, "polycube_shape_space"))
    sys.path[:0] = [d, build_dir]


def fresh_addon_scene(bpy):
    """An empty scene with the add-on enabled."""
    import addon_utils
    bpy.ops.wm.read_homefile(use_empty=True)
    addon_utils.enable("polycube_shape_space", default_set=True, handle_error=None)


def generator_object(bpy, name, r):
    """The random polycube `r` (polycube.random_polycube) as the active mesh object, its seams
    marked the add-on's way."""
    from polycube_shape_space import mesh_io
    obj = mesh_object(bpy, name, r["V"], r["F"])
    mesh_io.set_seams(obj, mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(obj.data), r["seams"]),
                      True)
    bpy.context.view_layer.objects.active = obj
    return obj


def write_json(path, rows):
    """The rows to `path` as JSON (nothing for an empty path)."""
    if path:
        with open(path, "w") as f:
            json.dump(rows, f, indent=2)


def mesh_object(bpy, name, V, faces):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(V).tolist(), [], np.asarray(faces).tolist())
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def workbench(bpy, scene, resolution, background=(0.95, 0.95, 0.96)):
    """The Workbench settings the README's pictures share (studio light, material colours, 16x
    anti-aliasing, a light background); returns the shading settings for the rest."""
    scene.render.engine = 'BLENDER_WORKBENCH'
    shading = scene.display.shading
    shading.light = 'STUDIO'
    shading.color_type = 'MATERIAL'
    shading.show_cavity = False
    scene.display.render_aa = '16'
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = 'Standard'
    world = bpy.data.worlds.new("World")
    world.color = background
    scene.world = world
    return shading


def render_png(bpy, scene, path):
    scene.render.filepath = os.path.abspath(path)
    scene.render.image_settings.file_format = 'PNG'
    bpy.ops.render.render(write_still=True)


def ortho_camera(bpy, scene, points, view):
    """An orthographic camera looking along -view at the bounding box of `points` (mathutils
    Vectors); returns it and the box diagonal. Framing (fit_view) is the caller's."""
    from mathutils import Vector
    lo = Vector([min(p[i] for p in points) for i in range(3)])
    hi = Vector([max(p[i] for p in points) for i in range(3)])
    center, radius = (lo + hi) / 2, (hi - lo).length
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.data.type = 'ORTHO'
    cam.location = center + view * radius * 2
    cam.rotation_euler = (-view).to_track_quat('-Z', 'Y').to_euler()
    cam.data.clip_end = radius * 10
    bpy.context.view_layer.update()
    return cam, radius


def fit_view(cam, points, resolution, margin):
    """Frame `points` (world Vectors) in the orthographic camera `cam`: centred by the lens
    shift, `margin` times the larger of their width and height (in the picture's aspect)."""
    inv = cam.matrix_world.inverted()
    proj = [inv @ p for p in points]
    ext_x = max(p.x for p in proj) - min(p.x for p in proj)
    ext_y = max(p.y for p in proj) - min(p.y for p in proj)
    cam.data.ortho_scale = margin * max(ext_x, ext_y * resolution[0] / resolution[1])
    cam.data.shift_x = (max(p.x for p in proj) + min(p.x for p in proj)) / 2 / cam.data.ortho_scale
    cam.data.shift_y = (max(p.y for p in proj) + min(p.y for p in proj)) / 2 / cam.data.ortho_scale
