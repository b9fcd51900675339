# Edge-length constraints (scale, flip, clear) and "Keep apart" on the polycube object.

import bpy
import numpy as np
import pytest

from helpers import finished, from_generator, int_attribute, run, select_only
from test_generate import addon_solution


@pytest.fixture
def generated(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=61, target_triangles=3000)
    finished(bpy.ops.polycube.generate)
    return src, src.polycube.polycube_object


def select_arc(obj, arc):
    ids = np.flatnonzero(int_attribute(obj.data, "arc") == arc)
    select_only(obj, edges=ids)
    bpy.context.view_layer.objects.active = obj


def longest_or_shortest(src, pick):
    """The solution, its arc lengths and the arc `pick` (np.argmax, np.argmin) takes by length."""
    sol = addon_solution(src)
    L0 = np.asarray(sol.arc_lengths).copy()
    return sol, L0, int(pick(np.abs(L0)))


def test_scale_length_then_clear(generated):
    src, obj = generated
    s = src.polycube
    sol, L0, arc = longest_or_shortest(src, np.argmax)
    select_arc(obj, arc)
    finished(bpy.ops.polycube.constraint_length, mode='SCALE', factor=0.5)
    assert len(s.constraints) == 1
    c = s.constraints[0]
    assert c.kind == 'LENGTH' and c.arc == arc
    assert abs(c.length - 0.5 * L0[arc]) < 1e-6
    finished(bpy.ops.polycube.generate)
    new = addon_solution(src)
    assert abs(new.arc_lengths[arc] - 0.5 * L0[arc]) < 1e-5
    # Same frame and permutation: the arc keeps its id and axis.
    assert np.array_equal(np.asarray(new.permutation), np.asarray(sol.permutation))
    # Clear the constraint of the selected edge and regenerate: back to the optimum.
    select_arc(obj, arc)
    finished(bpy.ops.polycube.constraint_clear)
    assert len(s.constraints) == 0
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert np.allclose(np.asarray(addon_solution(src).arc_lengths), L0, atol=1e-5)


def test_flip_direction(generated):
    src, obj = generated
    s = src.polycube
    _, L0, arc = longest_or_shortest(src, np.argmin)
    select_arc(obj, arc)
    finished(bpy.ops.polycube.constraint_length, mode='FLIP')
    assert s.constraints[0].kind == 'FLIP'
    assert abs(s.constraints[0].length + L0[arc]) < 1e-6
    res, msg = run(bpy.ops.polycube.generate)
    if res == {'FINISHED'}:
        assert abs(addon_solution(src).arc_lengths[arc] + L0[arc]) < 1e-5
    else:   # a flip may contradict the other constraints: a clear message, no crash
        assert "Cannot generate" in msg and "infeasible" in msg.lower()
        assert s.graph_ok  # the graph itself is still fine: only the constraints conflict
    assert len(s.constraints) == 1


def test_constraint_needs_an_arc_selected(generated):
    src, obj = generated
    select_only(obj)
    bpy.context.view_layer.objects.active = obj
    res, msg = run(bpy.ops.polycube.constraint_length, mode='SCALE', factor=2.0)
    assert res == {'CANCELLED'} and "Select an edge" in msg


def test_keep_apart(generated):
    src, obj = generated
    s = src.polycube
    sol = addon_solution(src)
    axis = np.asarray(sol.patch_axis)
    off = np.asarray(sol.offsets)
    patch = int_attribute(obj.data, "patch")
    # Two parallel patches: the X patches with the lowest and highest offsets.
    xs = np.flatnonzero(axis == 0)
    lo, hi = int(xs[np.argmin(off[xs])]), int(xs[np.argmax(off[xs])])
    select_only(obj, faces=np.flatnonzero((patch == lo) | (patch == hi)))
    bpy.context.view_layer.objects.active = obj
    finished(bpy.ops.polycube.keep_apart)
    c = s.constraints[0]
    assert c.kind == 'SEPARATION' and (c.patch_a, c.patch_b) == (hi, lo)
    assert abs(c.lower - s.solve.min_length) < 1e-9
    finished(bpy.ops.polycube.generate)
    new = np.asarray(addon_solution(src).offsets)
    assert new[hi] - new[lo] >= c.lower - 1e-7


def test_keep_apart_refuses_non_parallel(generated):
    src, obj = generated
    sol = addon_solution(src)
    axis = np.asarray(sol.patch_axis)
    a, b = int(np.flatnonzero(axis == 0)[0]), int(np.flatnonzero(axis == 1)[0])
    patch = int_attribute(obj.data, "patch")
    select_only(obj, faces=np.flatnonzero((patch == a) | (patch == b)))
    bpy.context.view_layer.objects.active = obj
    res, msg = run(bpy.ops.polycube.keep_apart)
    assert res == {'CANCELLED'} and "not parallel" in msg
    select_only(obj, faces=np.flatnonzero(patch == a))
    res, msg = run(bpy.ops.polycube.keep_apart)
    assert res == {'CANCELLED'} and "exactly two" in msg


def test_clear_all_and_by_index(generated):
    src, obj = generated
    s = src.polycube
    for arc in (0, 1, 2):
        select_arc(obj, arc)
        assert run(bpy.ops.polycube.constraint_length, mode='SCALE', factor=1.5)[0] == {'FINISHED'}
    assert len(s.constraints) == 3
    assert run(bpy.ops.polycube.constraint_clear, index=1)[0] == {'FINISHED'}
    assert [c.arc for c in s.constraints] == [0, 2]
    assert run(bpy.ops.polycube.constraint_clear, index=-2)[0] == {'FINISHED'}
    assert len(s.constraints) == 0


def test_constraints_from_edit_mode_of_the_polycube(generated):
    import bmesh
    src, obj = generated
    _, L0, arc = longest_or_shortest(src, np.argmax)
    bpy.context.view_layer.objects.active = obj
    arcs = int_attribute(obj.data, "arc")
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(obj.data)
    bm.edges.ensure_lookup_table()
    for f in bm.faces:
        f.select = False
    for e in bm.edges:
        e.select = False
    for v in bm.verts:
        v.select = False
    bm.edges[int(np.flatnonzero(arcs == arc)[0])].select = True
    bmesh.update_edit_mesh(obj.data)
    finished(bpy.ops.polycube.constraint_length, mode='SCALE', factor=0.75)
    assert src.polycube.constraints[0].arc == arc
    finished(bpy.ops.polycube.generate)
    assert obj.mode == 'EDIT'
    bpy.ops.object.mode_set(mode='OBJECT')
    assert abs(addon_solution(src).arc_lengths[arc] - 0.75 * L0[arc]) < 1e-5


def test_flip_on_a_box_is_infeasible_and_keeps_the_graph(fresh, pc):
    # On a box every face is a rectangle: its two parallel arcs have equal and opposite
    # lengths, so flipping one contradicts the sign its partner keeps from the mesh.
    src, _ = from_generator(pc, seed=3, boxes=0, face_with_hole=False, target_triangles=1500)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    obj = src.polycube.polycube_object
    select_arc(obj, 0)
    assert run(bpy.ops.polycube.constraint_length, mode='FLIP')[0] == {'FINISHED'}
    bpy.context.view_layer.objects.active = src
    res, msg = run(bpy.ops.polycube.generate)
    assert res == {'CANCELLED'}
    assert "infeasible_constraints" in msg
    assert src.polycube.graph_ok
    assert src.polycube.polycube_object == obj  # the last good polycube stays
