"""What the headless-Blender benchmarks share: the add-on (as polycube_shape_space) and the
native module on sys.path (from the CMake build dir or its python/ folder) and mesh objects
from arrays."""

import os
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def add_build_dir_argument(parser):
    parser.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))


def put_on_path(build_dir):
    if os.path.isdir(os.path.join(build_dir, "python")):   # the CMake build dir
        build_dir = os.path.join(build_dir, "python")
    d = tempfile.mkdtemp(prefix="polycube_bench_")
    os.symlink(os.path.join(ROOT, "addon"), os.path.join(d, "polycube_shape_space"))
    sys.path[:0] = [d, build_dir]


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
    Vectors); returns it and the box diagonal. Framing (ortho_scale, shift) is the caller's."""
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
