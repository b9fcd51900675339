# Marking the graph and Validate: statistics of valid graphs, every kind of invalid graph with
# its error code, and "Select" selecting the offending elements in Edit Mode.

import json

import bpy
import numpy as np
import pytest

from helpers import (edge_index, finished, from_generator, mesh_object, pydata_object, run,
                     selected, set_seams)

# A unit cube as six quads (CCW seen from outside); the add-on triangulates via loop_triangles.
CUBE_V = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]  # index = 4x + 2y + z
CUBE_Q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def cube(name="cube", faces=CUBE_Q, seams="all"):
    obj = pydata_object(name, CUBE_V, faces)
    me = obj.data
    if seams == "all":
        me.edges.foreach_set("use_seam", np.ones(len(me.edges), dtype=bool))
    else:
        set_seams(obj, seams)
    return obj


def codes(obj):
    return [p.code for p in obj.polycube.problems]


def problem_index(obj, code):
    return codes(obj).index(code)


def selection_after(obj, index):
    finished(bpy.ops.polycube.select_problem, index=index)
    assert obj.mode == 'EDIT'
    obj.update_from_editmode()
    me = obj.data
    return selected(me.vertices), selected(me.edges), selected(me.polygons)


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_valid_graph_statistics(fresh, pc, genus):
    obj, truth = from_generator(pc, genus=genus, seed=11 + genus, target_triangles=3000)
    finished(bpy.ops.polycube.validate)
    s = obj.polycube
    assert s.validated and s.graph_ok and len(s.problems) == 0
    assert (s.nodes, s.arcs, s.patches) == (truth["nodes"], truth["arcs"], truth["patches"])
    assert (s.genus, s.inner_loops) == (truth["genus"], truth["inner_loops"])
    assert s.dimension == truth["patches"] - 3
    assert "Valid graph" in s.status


def test_cube_of_quads_is_valid(fresh, pc):
    obj = cube()
    finished(bpy.ops.polycube.validate)
    s = obj.polycube
    assert (s.nodes, s.arcs, s.patches, s.genus, s.inner_loops, s.dimension) == (8, 12, 6, 0, 0, 3)


def test_seam_vertex_of_valence_four(fresh, pc):
    obj, truth = from_generator(pc, genus=0, seed=5, target_triangles=3000)
    me = obj.data
    node = int(truth["corner_vertices"][0])
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    extra = next(e.index for e in me.edges if node in e.vertices and not seam[e.index])
    me.edges[extra].use_seam = True
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'} and "Invalid graph" in msg
    assert "bad_seam_valence" in codes(obj)
    k = next(i for i, p in enumerate(obj.polycube.problems)
             if p.code == "bad_seam_valence" and node in json.loads(p.elements)["vertices"])
    verts, edges, faces = selection_after(obj, k)
    assert node in verts


def test_seam_vertex_of_valence_one(fresh, pc):
    obj, truth = from_generator(pc, genus=0, seed=6, target_triangles=3000)
    me = obj.data
    corners = set(int(v) for v in truth["corner_vertices"])
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    e = next(e for e in me.edges
             if seam[e.index] and not (set(e.vertices) & corners))
    ends = set(e.vertices)
    e.use_seam = False
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'}
    assert "bad_seam_valence" in codes(obj)
    named = set()
    for p in obj.polycube.problems:
        if p.code == "bad_seam_valence":
            import json
            named.update(json.loads(p.elements)["vertices"])
    assert ends <= named
    verts, _, _ = selection_after(obj, problem_index(obj, "bad_seam_valence"))
    assert verts & ends


def test_odd_patch_valence(fresh, pc):
    # A tetrahedron with all edges as seams: 4 patches with 3 corners each.
    V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    obj = mesh_object("tet", V, F, [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)])
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'}
    assert "odd_patch_valence" in codes(obj)
    _, _, faces = selection_after(obj, problem_index(obj, "odd_patch_valence"))
    assert faces


def test_too_few_patches(fresh, pc):
    # Theta graph on a cube: nodes at 000 and 111 joined by three paths -> 3 patches.
    paths = [(0, 4), (4, 6), (6, 7), (0, 2), (2, 3), (3, 7), (0, 1), (1, 5), (5, 7)]
    obj = cube(seams=paths)
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'}
    assert "too_few_patches" in codes(obj)


def test_open_mesh(fresh, pc):
    obj = cube(faces=CUBE_Q[:-1])
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'}
    assert "open_mesh" in codes(obj)
    _, edges, _ = selection_after(obj, problem_index(obj, "open_mesh"))
    boundary = {edge_index(obj.data)[k] for k in [(1, 5), (5, 7), (3, 7), (1, 3)]}
    assert boundary <= edges


def test_no_seams_is_a_clear_message(fresh, pc):
    cube(seams=[])
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'} and "No graph edges" in msg


def test_mark_and_clear_graph_in_edit_mode(fresh, pc):
    import bmesh
    obj = cube(seams=[])
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(obj.data)
    for e in bm.edges:
        e.select = True
    bmesh.update_edit_mesh(obj.data)
    finished(bpy.ops.polycube.mark_graph)
    res, msg = run(bpy.ops.polycube.validate)   # reads the edit-mesh
    assert res == {'FINISHED'}, msg
    assert obj.polycube.patches == 6
    finished(bpy.ops.polycube.clear_graph)
    bpy.ops.object.mode_set(mode='OBJECT')
    seam = np.zeros(len(obj.data.edges), dtype=bool)
    obj.data.edges.foreach_get("use_seam", seam)
    assert not seam.any()


def test_mark_graph_without_selection(fresh, pc):
    obj = cube(seams=[])
    from helpers import select_only
    select_only(obj)
    res, msg = run(bpy.ops.polycube.mark_graph)
    assert res == {'CANCELLED'} and "No edges selected" in msg


def test_quad_faces_map_back_to_polygons(fresh, pc):
    # Problems name triangles of the loop triangulation; Select shows the quads they lie in.
    paths = [(0, 4), (4, 6), (6, 7), (0, 2), (2, 3), (3, 7), (0, 1), (1, 5), (5, 7)]
    obj = cube(seams=paths)
    run(bpy.ops.polycube.validate)
    el = json.loads(obj.polycube.problems[problem_index(obj, "too_few_patches")].elements)
    assert all(0 <= f < 6 for f in el["faces"])
    if el["faces"]:
        _, _, faces = selection_after(obj, problem_index(obj, "too_few_patches"))
        assert faces == set(el["faces"])
