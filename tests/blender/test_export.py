# The seams go out with the mesh: File > Export > Wavefront with Layout Graph writes the mesh
# and its graph edges as `l` elements, which File > Import > Polycube OBJ and the command line
# read back; the bundled examples/example.blend carries the example with its seams marked.

import json
import os
import subprocess

import bpy
import numpy as np
import pytest

from conftest import BUILD_DIR, ROOT, enable_addon
from helpers import finished, from_generator, positions, quad_cube, run, set_seams

EXAMPLE = os.path.join(ROOT, "examples", "example.obj")


def seam_pairs(obj):
    """The seams of obj as a set of sorted vertex pairs."""
    me = obj.data
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    return {(int(min(a, b)), int(max(a, b))) for a, b in e.reshape(-1, 2)[seam]}


def polygons(obj):
    return [tuple(p.vertices) for p in obj.data.polygons]


def export_and_import(tmp_path, name="out"):
    path = str(tmp_path / (name + ".obj"))
    finished(bpy.ops.polycube.export_obj, filepath=path)
    finished(bpy.ops.polycube.import_obj, filepath=path)
    return path, bpy.context.active_object


def test_round_trip_keeps_vertices_faces_and_seams(fresh, pc, tmp_path):
    src, truth = from_generator(pc, genus=1, seed=12, target_triangles=2000)
    src.location = (3.0, -1.0, 0.5)                   # written in the object's own coordinates
    path, back = export_and_import(tmp_path)
    assert back != src and back.name == "out"
    assert np.array_equal(positions(back), positions(src))
    assert polygons(back) == polygons(src)
    assert seam_pairs(back) == seam_pairs(src) and len(seam_pairs(src)) == len(truth["seams"])
    # The module reads the same, and so does the command line: the graph is the generator's.
    m = pc.read_mesh(path)
    assert len(m["V"]) == len(truth["V"]) and len(m["seams"]) == len(truth["seams"])
    cli = os.path.join(os.path.dirname(BUILD_DIR), "polycube")
    stats = tmp_path / "graph.json"
    res = subprocess.run([cli, "graph", path, "--json", str(stats)], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    graph = json.loads(stats.read_text())
    assert (graph["nodes"], graph["arcs"], graph["patches"], graph["genus"]) == (
        truth["nodes"], truth["arcs"], truth["patches"], 1)
    assert "Exported" in src.polycube.status and "%d graph edges" % len(truth["seams"]) in \
        src.polycube.status


def test_polygons_are_written_as_polygons(fresh, pc, tmp_path):
    # A quad mesh goes out as quads (`f` with four corners); the importer fans them into
    # triangles, with the same vertices and seams.
    cube = quad_cube(n=3)
    path = str(tmp_path / "cube.obj")
    assert run(bpy.ops.polycube.export_obj, filepath=path)[0] == {'FINISHED'}
    faces = [line.split()[1:] for line in open(path) if line.startswith("f ")]
    assert len(faces) == len(cube.data.polygons) and all(len(f) == 4 for f in faces)
    assert sum(line.startswith("l ") for line in open(path)) == len(seam_pairs(cube))
    assert run(bpy.ops.polycube.import_obj, filepath=path)[0] == {'FINISHED'}
    back = bpy.context.active_object
    assert np.array_equal(positions(back), positions(cube))
    assert seam_pairs(back) == seam_pairs(cube)
    fans = {tuple(sorted((q[0], q[k], q[k + 1]))) for q in polygons(cube) for k in (1, 2)}
    assert {tuple(sorted(t)) for t in polygons(back)} == fans


def test_export_from_edit_mode_and_from_an_output(fresh, pc, tmp_path):
    # Edit Mode's unsaved seams go out; from an output object, its source is exported.
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1500)
    bpy.ops.object.mode_set(mode='EDIT')
    import bmesh
    bm = bmesh.from_edit_mesh(src.data)
    seam = next(e for e in bm.edges if e.seam)
    seam.seam = False
    pair = tuple(sorted(v.index for v in seam.verts))
    bmesh.update_edit_mesh(src.data)
    path = str(tmp_path / "edit.obj")
    assert run(bpy.ops.polycube.export_obj, filepath=path)[0] == {'FINISHED'}
    bpy.ops.object.mode_set(mode='OBJECT')
    m = pc.read_mesh(path)
    written = {tuple(sorted(map(int, e))) for e in m["seams"]}
    assert pair not in written and written == seam_pairs(src)
    set_seams(src, list(written) + [pair])
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    bpy.context.view_layer.objects.active = src.polycube.polycube_object
    path2 = str(tmp_path / "from_output.obj")
    assert run(bpy.ops.polycube.export_obj, filepath=path2)[0] == {'FINISHED'}
    assert np.array_equal(pc.read_mesh(path2)["V"], m["V"])


def test_export_refuses_what_it_cannot_write(fresh, pc, tmp_path):
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1500)
    res, msg = run(bpy.ops.polycube.export_obj, filepath=str(tmp_path / "missing" / "x.obj"))
    assert res == {'CANCELLED'} and "Cannot export" in msg
    (tmp_path / "folder.obj").mkdir()
    res, msg = run(bpy.ops.polycube.export_obj, filepath=str(tmp_path / "folder.obj"))
    assert res == {'CANCELLED'} and "Cannot export" in msg
    # Without seams it writes the mesh and says the file has no graph.
    me = src.data
    me.edges.foreach_set("use_seam", np.zeros(len(me.edges), dtype=bool))
    path = str(tmp_path / "plain.obj")
    res, msg = run(bpy.ops.polycube.export_obj, filepath=path)
    assert res == {'FINISHED'} and "no graph edges" in src.polycube.status
    assert len(pc.read_mesh(path)["seams"]) == 0


def test_menus_offer_export_and_import():
    import polycube_shape_space.panels as panels
    assert panels._export_menu in bpy.types.TOPBAR_MT_file_export._dyn_ui_initialize()
    assert panels._import_menu in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()


def test_example_blend_has_the_example_with_its_seams(fresh, pc):
    m = pc.read_mesh(EXAMPLE)
    bpy.ops.wm.open_mainfile(filepath=os.path.join(ROOT, "examples", "example.blend"))
    enable_addon()
    obj = bpy.data.objects["example"]
    assert np.allclose(positions(obj), m["V"], atol=1e-6)
    assert polygons(obj) == [tuple(int(i) for i in t) for t in m["F"]]
    assert seam_pairs(obj) == {tuple(sorted(map(int, e))) for e in m["seams"]}
    assert obj.polycube.status == ""
    bpy.context.view_layer.objects.active = obj
    assert run(bpy.ops.polycube.validate)[0] == {'FINISHED'}
    s = obj.polycube
    assert (s.nodes, s.arcs, s.patches, s.genus, s.inner_loops) == (36, 54, 21, 1, 3)


def test_write_obj_refuses_bad_polygons(pc, tmp_path):
    V = np.eye(3)
    path = str(tmp_path / "bad.obj")
    for polygons, lines, what in (([[0, 1]], np.zeros((0, 2), np.int32), "at least 3"),
                                  ([[0, 1, 3]], np.zeros((0, 2), np.int32), "missing"),
                                  ([[0, 1, 2]], np.array([[0, 5]], np.int32), "missing")):
        with pytest.raises(ValueError, match=what):
            pc.write_obj(path, V, polygons, lines)
    assert not os.path.exists(path)
