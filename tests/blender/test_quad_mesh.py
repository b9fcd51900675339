# Quad Mesh: the object <source>_quads (all quads, closed, Euler characteristic 2 - 2g, on the
# source's surface, irregular vertices exactly at the polycube's corners), subdivision levels
# and schemes, sizing by cell or face count, the figures on Object.polycube and in the panel,
# replacement without orphans, persistence and failure modes.

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from conftest import enable_addon
from helpers import (again_replaces_without_orphans, cgal_object, finished, float_attribute,
                     from_generator, int_attribute, meshed, move_source, output_quads, output_shift, positions,
                     quads, refused_for_invalid_graph, refused_in_edit_mode_of_output,
                     refused_without_graph, run, select_only, selected, world_positions)
from test_generate import diag
from test_panels import draw_all, drawn


def quad_meshed(pc, genus=1, seed=21, generate=True, **kw):
    kw.setdefault("target_triangles", 3000)
    return meshed(pc, "quads", generate, genus=genus, seed=seed, **kw)


def edge_face_counts(me):
    """Number of faces around each edge of the mesh."""
    edge_of_loop = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("edge_index", edge_of_loop)
    return np.bincount(edge_of_loop, minlength=len(me.edges))


def valences(me):
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    return np.bincount(e, minlength=len(me.vertices))


def check_quad_mesh(src, truth, qobj):
    """Invariants every quad mesh of a polycube has."""
    s = src.polycube
    me = qobj.data
    Q = output_quads(src, qobj, "_quads")
    assert (edge_face_counts(me) == 2).all()              # closed and manifold
    assert len(me.vertices) - len(me.edges) + len(me.polygons) == 2 - 2 * truth["genus"]
    assert len(np.unique(Q)) == len(me.vertices)          # no loose vertices
    # Irregular vertices: exactly the polycube's corners (valence 3, 5, 7 or 9).
    val = valences(me)
    corner = int_attribute(me, "corner")
    assert int((val != 4).sum()) == truth["nodes"] == s.nodes
    assert set(np.flatnonzero(val != 4).tolist()) == set(np.flatnonzero(corner >= 0).tolist())
    assert sorted(corner[corner >= 0].tolist()) == list(range(truth["nodes"]))
    # Each face names its polycube face (patch).
    assert set(int_attribute(me, "patch").tolist()) == set(range(truth["patches"]))
    # Figures on Object.polycube.
    assert s.quads.faces == len(me.polygons) and s.quads.vertices == len(me.vertices)
    assert s.quads.irregular == truth["nodes"]
    assert 0 < s.quads.min_scaled_jacobian <= s.quads.mean_scaled_jacobian <= 1 + 1e-9
    check_face_jacobians(s.quads, me)
    assert s.quads.turned_over == 0 and "face away" not in s.status
    assert 0 <= s.quads.hausdorff < 0.05
    assert s.quads.coarse_faces > 0 and s.quads.cell > 0 and s.quads.time_ms > 0
    assert not s.quads.stale
    assert "Quad mesh '%s'" % qobj.name in s.status
    return Q


def check_face_jacobians(q, me):
    """The per-quad Jacobians on the faces: the panel's figures are theirs."""
    sj, surface = float_attribute(me, "scaled_jacobian"), float_attribute(me, "surface_jacobian")
    assert len(sj) == len(surface) == q.faces
    assert sj.min() == pytest.approx(q.min_scaled_jacobian, abs=1e-6)
    assert int((surface <= 0).sum()) == q.folded
    return np.minimum(sj, surface)


def surface_distance(src, qobj):
    """Largest distance of a quad vertex to the source's triangles (world space, the quads
    brought back from beside the source), and the source's bounding-box diagonal."""
    W = world_positions(src)
    src.data.calc_loop_triangles()
    tris = np.empty(len(src.data.loop_triangles) * 3, dtype=np.int64)
    src.data.loop_triangles.foreach_get("vertices", tris)
    tree = BVHTree.FromPolygons(W.tolist(), tris.reshape(-1, 3).tolist())
    d = 0.0
    for p in world_positions(qobj) - output_shift(src, qobj):
        hit = tree.find_nearest(Vector(p))
        assert hit[0] is not None
        d = max(d, hit[3])
    return d, diag(W)


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_quad_mesh_object(fresh, pc, genus):
    src, truth, qobj = quad_meshed(pc, genus=genus, seed=21 + genus)
    Q = check_quad_mesh(src, truth, qobj)
    d, D = surface_distance(src, qobj)
    assert d < 1e-4 * D
    # The core's two-sided figure agrees (quads back to the source and vice versa).
    q = pc.quad_quality(positions(qobj), Q, positions(src), truth["F"])
    assert q["faces"] == len(Q) and q["irregular"] == truth["nodes"]
    assert abs(q["hausdorff"] - src.polycube.quads.hausdorff) < 1e-6
    assert q["euler"] == 2 - 2 * truth["genus"]


def test_levels_multiply_faces_by_four(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=1, seed=33)
    s = src.polycube
    s.quads.cell_size = 0.08
    counts = {}
    for level in (0, 1, 2):
        s.quads.level = level
        finished(bpy.ops.polycube.quad_mesh)
        assert s.quads.object == qobj
        check_quad_mesh(src, truth, qobj)
        counts[level] = (s.quads.coarse_faces, len(qobj.data.polygons))
    coarse = counts[0][0]
    for level, (c, n) in counts.items():
        assert c == coarse and n == 4 ** level * coarse
    assert counts[0][1] == coarse


def test_untangle_switch(fresh, pc):
    # A strongly smoothed polycube at coarse cells: the pulled-back quads fold; untangled they
    # do not, with the same quads.
    src, truth = from_generator(pc, genus=0, seed=4, target_triangles=3000, smooth=1.0)
    s = src.polycube
    s.quads.cell_size = 0.1
    s.quads.untangle = False
    finished(bpy.ops.polycube.quad_mesh)
    assert s.quads.min_scaled_jacobian <= 0 and "folded" in s.status
    qobj = s.quads.object
    loops = quads(qobj.data).copy()
    s.quads.untangle = True
    finished(bpy.ops.polycube.quad_mesh)
    assert s.quads.object == qobj and np.array_equal(quads(qobj.data), loops)
    check_quad_mesh(src, truth, qobj)
    d, D = surface_distance(src, qobj)
    assert d < 1e-4 * D


def test_catmull_clark_and_moved_source(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=34, target_triangles=3000, smooth=0.3,
                                noise=0.05)
    move_source(src)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    src.polycube.quads.scheme = 'catmark'
    src.polycube.quads.level = 2
    finished(bpy.ops.polycube.quad_mesh)
    qobj = src.polycube.quads.object
    check_quad_mesh(src, truth, qobj)
    assert len(qobj.data.polygons) == 16 * src.polycube.quads.coarse_faces
    d, D = surface_distance(src, qobj)
    assert d < 1e-4 * D


def test_face_count_sizing(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=35, target_triangles=3000)
    s = src.polycube
    s.quads.sizing = 'FACES'
    for target in (1500, 6000):
        s.quads.target_faces = target
        finished(bpy.ops.polycube.quad_mesh)
        check_quad_mesh(src, truth, s.quads.object)
        assert target / 2.5 < s.quads.faces < target * 2.5, (target, s.quads.faces)


def test_without_generate_fits_afresh(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=1, seed=36, generate=False)
    check_quad_mesh(src, truth, qobj)
    assert src.polycube.polycube_object is None     # nothing else was created


def test_constraints_of_generate_are_kept(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=37)
    s = src.polycube
    s.quads.level = 0
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    before = s.quads.coarse_faces
    pcobj = s.polycube_object
    arcs = int_attribute(pcobj.data, "arc")
    longest = int(np.argmax(np.abs(addon_arc_lengths(src))))
    select_only(pcobj, edges=np.flatnonzero(arcs == longest))
    bpy.context.view_layer.objects.active = pcobj
    finished(bpy.ops.polycube.constraint_length, mode='SCALE', factor=2.0)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert s.quads.stale
    finished(bpy.ops.polycube.quad_mesh)
    check_quad_mesh(src, truth, qobj)
    assert s.quads.coarse_faces > before        # the longer polycube needs more cells


def addon_arc_lengths(src):
    from test_generate import addon_solution
    return np.asarray(addon_solution(src).arc_lengths_for(np.zeros(src.polycube.dimension)))


def test_sliders_shape_the_quads_and_mark_stale(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=1, seed=51, smooth=0.2)
    s = src.polycube
    s.quads.level = 0
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    s.coefficients[0].value = 0.01
    assert s.slider_valid, s.slider_message
    assert s.quads.stale
    finished(bpy.ops.polycube.quad_mesh)
    check_quad_mesh(src, truth, qobj)
    assert abs(s.coefficients[0].value - 0.01) < 1e-9     # sliders left alone
    s.coefficients[0].value = 0.5
    assert not s.slider_valid
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "not valid" in msg and "Make Valid" in msg


def test_again_replaces_without_orphans(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=5)
    again_replaces_without_orphans(src, "quads", "level", (2, 1), "_quads")
    check_quad_mesh(src, truth, qobj)


def test_figures_in_the_panel(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=92, target_triangles=1500)
    log = draw_all(bpy.context)
    assert ("operator", "polycube.quad_mesh") in log
    for prop in ("quads.level", "quads.scheme", "quads.untangle", "quads.crease_angle",
                 "quads.cell_size"):
        assert ("prop", prop) in log
    assert ("prop", "quads.target_faces") not in log
    src.polycube.quads.sizing = 'FACES'
    assert ("prop", "quads.target_faces") in draw_all(bpy.context)
    assert ("prop", "quads.object") not in log
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    s = src.polycube
    for active in (src, s.quads.object):
        labels = drawn("label", active)
        assert ("Vertices %d   Irregular %d" % (s.quads.vertices, truth["nodes"])) in labels
        assert any(t.startswith("Faces %d (%d cells)" % (s.quads.faces, s.quads.coarse_faces))
                   for t in labels)
        assert any(t.startswith("Scaled Jacobian %.3f min" % s.quads.min_scaled_jacobian)
                   for t in labels)
        assert any(t.startswith("Hausdorff") for t in labels)
        assert any("ms" in t and t.startswith("Cell") for t in labels)
    bpy.context.view_layer.objects.active = src
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert any("Quad Mesh again" in t for t in drawn("label"))


def test_save_reopen_keeps_the_quads(fresh, pc, tmp_path):
    import polycube_shape_space.state as state
    src, truth, qobj = quad_meshed(pc, genus=1, seed=71)
    s = src.polycube
    P = positions(qobj).copy()
    figures = (s.quads.faces, s.quads.irregular, s.quads.min_scaled_jacobian, s.quads.hausdorff)
    name, qname = src.name, qobj.name
    path = str(tmp_path / "quads.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_empty=True)
    enable_addon()
    state.clear_cache()                      # a new session
    bpy.ops.wm.open_mainfile(filepath=path)
    enable_addon()
    src = bpy.data.objects[name]
    s = src.polycube
    qobj = s.quads.object
    assert qobj is not None and qobj.name == qname and qobj.polycube.source_object == src
    assert np.allclose(positions(qobj), P)
    assert (s.quads.faces, s.quads.irregular, s.quads.min_scaled_jacobian, s.quads.hausdorff) == \
        figures
    check_quad_mesh(src, truth, qobj)
    # Quad Mesh again after the reopen: the same mesh.
    bpy.context.view_layer.objects.active = src
    finished(bpy.ops.polycube.quad_mesh)
    assert s.quads.object == qobj and np.allclose(positions(qobj), P, atol=1e-6)


def test_one_undo_step():
    import polycube_shape_space.mesher_operators as ops
    assert {'REGISTER', 'UNDO'} <= ops.POLYCUBE_OT_quad_mesh.bl_options


# ---------------------------------------------------------------------------------------------
# Failure modes: clear messages, nothing half-written

def test_no_graph(fresh, pc):
    refused_without_graph(pc, "quads")


def test_invalid_graph(fresh, pc):
    refused_for_invalid_graph(pc, "quads")
    assert ("list", "problems") in draw_all(bpy.context)


def test_cell_larger_than_the_shortest_arc(fresh, pc):
    # Every arc keeps at least one cell: a cell longer than the shortest polycube edge stretches
    # it, and the quads fold (untangled, they do not here). The result is kept, with a warning
    # that says what to change.
    src, truth, qobj = quad_meshed(pc, genus=1, seed=3)
    s = src.polycube
    fine = s.quads.faces
    s.quads.cell_size = 0.5
    s.quads.level = 0
    s.quads.untangle = False
    finished(bpy.ops.polycube.quad_mesh)
    assert "longer than the shortest polycube edge" in s.status
    assert "use a smaller cell size or more faces" in s.status
    assert s.quads.min_scaled_jacobian <= 0 and "folded" in s.status
    assert len(quads(qobj.data)) == s.quads.faces < fine
    s.quads.untangle = True
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    assert "longer than the shortest polycube edge" in s.status and "folded" not in s.status
    s.quads.cell_size = 0.05
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    assert "shortest polycube edge" not in s.status and "folded" not in s.status


def test_too_many_quads_is_refused(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=4)
    P = positions(qobj).copy()
    s = src.polycube
    # The core's guards (IntegerPolycubeOptions::max_cells, QuadMeshOptions::max_faces) refuse
    # them before any grid is built; their messages, with the code, are the report.
    s.quads.cell_size = 1e-4
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "cells on the surface (cell size 0.0001)" in msg, msg
    assert "more than max_cells" in msg and "[invalid_argument]" in msg
    s.quads.cell_size = 0.05
    s.quads.level = 8
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "level 8 would make" in msg, msg
    assert "more than max_faces" in msg and "[invalid_argument]" in msg
    s.quads.level, s.quads.sizing, s.quads.target_faces = 1, 'FACES', 1_000_000_000
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "faces must be at most max_faces" in msg, msg
    assert np.array_equal(positions(qobj), P)      # the last quads are left alone


def test_mesh_changed_since_generate(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=83)
    P = positions(qobj).copy()
    src.data.vertices[0].co.x += 0.01
    src.data.update()
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "changed since the last Generate" in msg
    assert np.array_equal(positions(qobj), P)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    finished(bpy.ops.polycube.quad_mesh)


def test_quad_object_in_edit_mode(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=84)
    refused_in_edit_mode_of_output(src, "quads")


def test_quad_object_deleted_is_made_again(fresh, pc):
    src, truth, qobj = quad_meshed(pc, genus=0, seed=85)
    bpy.data.objects.remove(qobj)
    bpy.context.view_layer.objects.active = src
    finished(bpy.ops.polycube.quad_mesh)
    check_quad_mesh(src, truth, src.polycube.quads.object)


def test_modifiers_use_the_base_mesh(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=86, target_triangles=1500)
    src.modifiers.new("Subdivision", 'SUBSURF')
    finished(bpy.ops.polycube.quad_mesh)
    assert "base mesh" in src.polycube.status
    check_quad_mesh(src, truth, src.polycube.quads.object)


@pytest.mark.real
def test_creases_move_quad_vertices_onto_sharp_edges(fresh, pc, tmp_path):
    # fandisk has sharp edges inside its charts that no seam follows: Creases (45 degrees) moves
    # quad vertices onto them, the same quads, none worse; off by default.
    src = cgal_object(pc, tmp_path, "fandisk")
    assert run(bpy.ops.polycube.propose_seams)[0] == {'FINISHED'}
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    q = src.polycube.quads
    assert q.crease_angle == 0
    q.sizing, q.target_faces = 'FACES', 4000
    finished(bpy.ops.polycube.quad_mesh)
    before, loops, worst = positions(q.object), quads(q.object.data).copy(), q.min_scaled_jacobian
    q.crease_angle = math.radians(45)
    finished(bpy.ops.polycube.quad_mesh)
    assert np.array_equal(quads(q.object.data), loops)
    moved = np.linalg.norm(positions(q.object) - before, axis=1) > 1e-9 * diag(positions(src))
    assert 0 < moved.sum() < 0.2 * len(moved)
    assert q.min_scaled_jacobian >= worst - 1e-9


@pytest.mark.real
def test_cells_too_coarse_for_the_rounded_polycube(fresh, pc, tmp_path):
    # CGAL's cow at the default cell: rounding makes a notch at the neck a whole cell deep, so
    # the map onto the integer polycube folds; the quads go through the polycube's own map
    # instead, and the status says so. Whatever quads face away are counted and reported.
    src = cgal_object(pc, tmp_path, "cow")
    assert run(bpy.ops.polycube.propose_seams)[0] == {'FINISHED'}
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    s = src.polycube
    finished(bpy.ops.polycube.quad_mesh)
    assert "the polycube's own map" in s.status
    me = s.quads.object.data
    assert s.quads.faces == len(me.polygons) > 500
    assert all(len(p.vertices) == 4 for p in me.polygons)
    assert (s.quads.turned_over > 0) == ("face away" in s.status)
    assert (s.quads.folded > 0) == ("fold over the surface" in s.status)
    # Select Bad Cells: exactly the quads with a corner <= 0, in Edit Mode of the quads.
    worst = check_face_jacobians(s.quads, me)
    assert s.quads.folded > 0 and "Select Bad Cells" in drawn("button")
    bpy.ops.object.mode_set(mode='EDIT')  # from the source's Edit Mode
    finished(bpy.ops.polycube.select_bad_cells, output='QUADS')
    qobj = s.quads.object
    assert qobj.mode == 'EDIT' and bpy.context.view_layer.objects.active is qobj
    assert src.mode == 'OBJECT'
    finished(bpy.ops.polycube.select_bad_cells, output='QUADS')  # again, in the quads' own
    bpy.ops.object.mode_set(mode='OBJECT')
    assert selected(me.polygons) == set(np.flatnonzero(worst <= 0).tolist())


def test_select_bad_cells_refuses_what_it_cannot_select(fresh, pc):
    # Nothing to select on good quads, no hex mesh yet, the quads hidden or their Jacobians gone:
    # each refused with why, the selection and the mode as they were.
    src, truth, qobj = quad_meshed(pc)
    assert src.polycube.quads.folded == 0 and src.polycube.quads.min_scaled_jacobian > 0
    assert "Select Bad Cells" not in drawn("button")
    before = selected(qobj.data.polygons)
    for output, why in (('QUADS', "nothing to select"), ('HEX', "No hex mesh yet")):
        res, msg = run(bpy.ops.polycube.select_bad_cells, output=output)
        assert res == {'CANCELLED'} and why in msg
    qobj.hide_set(True)
    res, msg = run(bpy.ops.polycube.select_bad_cells)
    assert res == {'CANCELLED'} and "is hidden" in msg
    qobj.hide_set(False)
    qobj.data.attributes.remove(qobj.data.attributes["surface_jacobian"])
    res, msg = run(bpy.ops.polycube.select_bad_cells)
    assert res == {'CANCELLED'} and "lost its per-face Jacobians" in msg
    assert qobj.mode == src.mode == 'OBJECT' and selected(qobj.data.polygons) == before
