# Propose Seams: an automatic layout graph marked as seams and validated; seams the user marked
# are kept (locked) unless "Replace existing seams" is on; failures leave the seams alone.

import json

import bpy
import numpy as np
import pytest

from helpers import (cgal_object, edge_index, finished, from_generator, mesh_object, positions,
                     quad_cube, run)


def seam_flags(obj):
    if obj.mode == 'EDIT':
        obj.update_from_editmode()
    s = np.zeros(len(obj.data.edges), dtype=bool)
    obj.data.edges.foreach_get("use_seam", s)
    return s


def clear_seams(obj):
    obj.data.edges.foreach_set("use_seam", np.zeros(len(obj.data.edges), dtype=bool))
    obj.data.update()


def check_graph(s, genus):
    assert s.validated and s.graph_ok and len(s.problems) == 0
    assert s.patches >= 6 and s.nodes >= 8 and s.arcs >= 12
    assert s.genus == genus
    assert s.nodes - s.arcs + s.patches - s.inner_loops == 2 - 2 * genus
    assert s.dimension == s.patches - 3


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_propose_on_bare_mesh_then_generate(fresh, pc, genus):
    src, truth = from_generator(pc, genus=genus, seed=61 + genus, target_triangles=3000)
    clear_seams(src)
    finished(bpy.ops.polycube.propose_seams)
    s = src.polycube
    check_graph(s, truth["genus"])
    assert seam_flags(src).sum() > 0
    assert "Proposed" in s.status and "Valid graph" in s.status
    # The proposal is a usable graph: Generate and Parameterize run on it.
    finished(bpy.ops.polycube.generate)
    assert s.valid
    finished(bpy.ops.polycube.parameterize)
    assert (s.mesh.inverted, s.mesh.degenerate) == (0, 0)


def test_marks_exactly_the_core_proposal(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=65, target_triangles=2500, smooth=0.3,
                                noise=0.05)
    clear_seams(src)
    src.polycube.proposal.detail = 0.7
    finished(bpy.ops.polycube.propose_seams)
    assert "detail 0.70" in src.polycube.status
    V = np.asarray(truth["V"])
    p = pc.propose(V, np.asarray(truth["F"]), detail=0.7)
    idx = edge_index(src.data)
    expected = {idx[(int(min(a, b)), int(max(a, b)))] for a, b in np.asarray(p["seams"])}
    assert set(np.flatnonzero(seam_flags(src)).tolist()) == expected


@pytest.mark.parametrize("genus", [0, 1])
def test_existing_seams_are_kept_when_not_replacing(fresh, pc, genus):
    src, truth = from_generator(pc, genus=genus, seed=66 + genus, target_triangles=2500)
    before = seam_flags(src).copy()
    assert before.sum() > 0 and not src.polycube.proposal.replace
    finished(bpy.ops.polycube.propose_seams)
    after = seam_flags(src)
    assert after[before].all()              # every marked seam stays
    assert "kept" in src.polycube.status
    check_graph(src.polycube, truth["genus"])


def test_partial_seams_are_kept(fresh, pc):
    # The user marked one closed chain: the boundary loop around one patch of the truth.
    src, truth = from_generator(pc, genus=0, seed=68, target_triangles=2500)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    import polycube_shape_space.state as state
    sol = state.get_solution(src)[0]["solution"]
    patches = np.asarray(sol.arc_patches)
    p = int(np.bincount(patches.ravel()).argmin())         # a patch with few arcs
    chain = [np.asarray(vs) for a, vs in enumerate(sol.arc_vertices) if p in patches[a]]
    pairs = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in chain])
    idx = edge_index(src.data)
    keep = np.zeros(len(src.data.edges), dtype=bool)
    keep[[idx[(int(min(a, b)), int(max(a, b)))] for a, b in pairs]] = True
    src.data.edges.foreach_set("use_seam", keep)
    src.data.update()
    finished(bpy.ops.polycube.propose_seams)
    assert seam_flags(src)[keep].all()
    check_graph(src.polycube, 0)


def test_replace_existing_seams(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=69, target_triangles=2500)
    # A stray seam far from any sensible chart boundary would be kept without Replace.
    flags = np.zeros(len(src.data.edges), dtype=bool)
    flags[:40] = True
    src.data.edges.foreach_set("use_seam", flags)
    src.data.update()
    src.polycube.proposal.replace = True
    finished(bpy.ops.polycube.propose_seams)
    p = pc.propose(np.asarray(truth["V"]), np.asarray(truth["F"]),
                   detail=src.polycube.proposal.detail)
    idx = edge_index(src.data)
    expected = {idx[(int(min(a, b)), int(max(a, b)))] for a, b in np.asarray(p["seams"])}
    assert set(np.flatnonzero(seam_flags(src)).tolist()) == expected
    assert "replacing" in src.polycube.status
    check_graph(src.polycube, 0)


def test_edit_mode(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=70, target_triangles=2000)
    clear_seams(src)
    bpy.ops.object.mode_set(mode='EDIT')
    finished(bpy.ops.polycube.propose_seams)
    assert src.mode == 'EDIT'
    assert seam_flags(src).sum() > 0
    check_graph(src.polycube, 0)
    bpy.ops.object.mode_set(mode='OBJECT')
    assert seam_flags(src).sum() > 0


def test_open_mesh_is_refused_and_seams_stay(fresh, pc):
    r = pc.random_polycube(genus=0, seed=71, target_triangles=2000)
    src = mesh_object("open", r["V"], np.asarray(r["F"])[1:], r["seams"])
    before = seam_flags(src).copy()
    res, msg = run(bpy.ops.polycube.propose_seams)
    assert res == {'CANCELLED'}, msg
    assert "seams left unchanged" in msg or "Cannot propose" in msg
    assert np.array_equal(seam_flags(src), before)
    assert len(src.polycube.problems) > 0


def test_operator_is_one_undo_step(fresh):
    import polycube_shape_space.mesher_operators as ops
    assert {'REGISTER', 'UNDO'} <= set(ops.POLYCUBE_OT_propose_seams.bl_options)


@pytest.mark.real
def test_layout_that_does_not_embed_is_marked_with_a_warning(fresh, pc, tmp_path):
    # CGAL's elephant (genus 3): none of the first 9 attempts gives a layout that embeds, some
    # give valid ones. The seams are marked (the graph is valid, a start for editing) and the
    # status says so.
    src = cgal_object(pc, tmp_path, "elephant")
    src.polycube.proposal.attempts = 9
    finished(bpy.ops.polycube.propose_seams)
    s = src.polycube
    assert s.graph_ok and seam_flags(src).sum() > 0
    assert "does not embed as a valid polycube" in s.status and "9 attempts" in s.status
    # The attempts setting reaches the solver.
    s.proposal.attempts, s.proposal.replace = 3, True
    assert run(bpy.ops.polycube.propose_seams)[0] == {'FINISHED'}
    assert "3 attempts" in s.status and "9 attempts" not in s.status
    res, msg = run(bpy.ops.polycube.generate)
    assert res == {'CANCELLED'} or not s.valid


@pytest.mark.real
def test_handles_too_small_for_a_tunnel_are_named_and_selectable(fresh, pc, tmp_path):
    # CGAL's femur has two tunnels of a few dozen triangles (mesh defects): no layout exists at
    # any detail. The failure names each handle with its faces, which Select picks, and the
    # mesh keeps its (no) seams.
    src = cgal_object(pc, tmp_path, "femur")
    src.polycube.proposal.attempts = 1
    res, msg = run(bpy.ops.polycube.propose_seams)
    assert res == {'CANCELLED'}, msg
    assert "seams left unchanged" in msg and "handle of the mesh" in msg
    assert seam_flags(src).sum() == 0
    problems = src.polycube.problems
    handles = [i for i, p in enumerate(problems) if "handle of the mesh" in p.message]
    assert len(handles) == 2 and all(problems[i].code == "patch_with_handle" for i in handles)
    finished(bpy.ops.polycube.select_problem, index=handles[0])
    src.update_from_editmode()
    selected = np.zeros(len(src.data.polygons), dtype=bool)
    src.data.polygons.foreach_get("select", selected)
    faces = json.loads(problems[handles[0]].elements)["faces"]
    assert 0 < selected.sum() == len(faces) < 0.01 * len(src.data.polygons)
    assert selected[faces].all()


@pytest.mark.real
def test_small_handles_are_filled_on_request(fresh, pc, tmp_path):
    # Femur's two handles too small for a tunnel are cut and capped (one undo step); a layout
    # then goes through. A mesh without such handles is left as it was.
    src = cgal_object(pc, tmp_path, "femur")
    src.polycube.proposal.attempts = 1
    assert run(bpy.ops.polycube.propose_seams)[0] == {'CANCELLED'}
    nv = len(src.data.vertices)
    finished(bpy.ops.polycube.fill_small_handles)
    assert "Filled 2 small handle(s)" in src.polycube.status and len(src.polycube.problems) == 0
    me = src.data
    euler = len(me.vertices) - len(me.edges) + len(me.polygons)
    assert euler == 2 and len(me.vertices) <= nv + 4  # genus 0; two cap centres per handle
    src.polycube.proposal.attempts = 9
    res, msg = run(bpy.ops.polycube.propose_seams)
    assert res == {'FINISHED'}, msg
    assert "does not embed" not in msg and "folds" not in msg

    other, _ = from_generator(pc, "box", seed=3, genus=1)
    before = positions(other).copy()
    res, msg = run(bpy.ops.polycube.fill_small_handles)
    assert res == {'CANCELLED'} and "no handle within" in msg
    assert np.array_equal(positions(other), before)


@pytest.mark.real
def test_handles_that_may_keep_a_valid_layout_from_going_through_are_named(fresh, pc, tmp_path):
    # In its first 9 attempts elephant's valid layouts find no polycube round its curled tail
    # and trunk, two handles within about 4 % of the area each. Propose Seams marks the layout,
    # warns, lists both handles and sets Max Area to what fills them; filled on request
    # (genus 3 -> 1), a layout goes through.
    src = cgal_object(pc, tmp_path, "elephant")
    s = src.polycube
    s.proposal.attempts = 9
    finished(bpy.ops.polycube.propose_seams)
    assert "does not embed" in s.status and seam_flags(src).sum() > 0
    assert s.graph_ok and [p.code for p in s.problems] == ["patch_with_handle"] * 2
    for p in s.problems:
        faces = json.loads(p.elements)["faces"]
        assert 0.01 * len(src.data.polygons) < len(faces) < 0.1 * len(src.data.polygons)
    assert s.proposal.fill_max_area == pytest.approx(0.05)
    finished(bpy.ops.polycube.fill_small_handles)
    me = src.data
    assert "Filled 2 small handle(s)" in s.status
    assert len(me.vertices) - len(me.edges) + len(me.polygons) == 0  # genus 1
    # The seams of the layout that did not go through are kept where their edges remain; some
    # now end on a cap, and the proposal says how to discard them.
    kept = seam_flags(src).copy()
    s.proposal.attempts = 1
    res, msg = run(bpy.ops.polycube.propose_seams)
    assert res == {'CANCELLED'} and "Replace Seams discards them" in msg, msg
    assert np.array_equal(seam_flags(src), kept)
    s.proposal.attempts, s.proposal.replace = 21, True
    finished(bpy.ops.polycube.propose_seams)
    assert "does not embed" not in s.status and "folds" not in s.status and len(s.problems) == 0


def test_fill_small_handles_refuses_quads_and_edit_mode(fresh, pc):
    # It rebuilds the mesh from triangles, so polygons must be triangles, and Edit Mode would
    # hold a stale copy: both are refused with the mesh unchanged.
    cube = quad_cube()
    nf = len(cube.data.polygons)
    res, msg = run(bpy.ops.polycube.fill_small_handles)
    assert res == {'CANCELLED'} and "triangulate" in msg
    assert len(cube.data.polygons) == nf
    tris, _ = from_generator(pc, "tris", seed=4, genus=1)
    bpy.ops.object.mode_set(mode='EDIT')
    res, msg = run(bpy.ops.polycube.fill_small_handles)
    bpy.ops.object.mode_set(mode='OBJECT')
    assert res == {'CANCELLED'} and "Leave Edit Mode" in msg
