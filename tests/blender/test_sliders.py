# Sliders per basis vector: live updates without re-solving, exact motion along the patch's
# axis, Reset, the validity flags when an arc becomes zero, and Make Valid.

import bpy
import numpy as np
import pytest

from helpers import finished, from_generator, int_attribute, positions, run
from test_generate import addon_solution


@pytest.fixture
def generated(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=51, target_triangles=3000, smooth=0.2)
    finished(bpy.ops.polycube.generate)
    return src, src.polycube.polycube_object


def patch_vertices(obj, p):
    patch = int_attribute(obj.data, "patch")
    return {v for poly, q in zip(obj.data.polygons, patch) if q == p for v in poly.vertices}


def test_one_slider_per_basis_vector(generated):
    src, obj = generated
    s = src.polycube
    sol = addon_solution(src)
    assert len(s.coefficients) == s.dimension == s.patches - 3
    assert [c.patch for c in s.coefficients] == [int(p) for p in sol.free_patches]
    assert [c.axis for c in s.coefficients] == [int(sol.patch_axis[p]) for p in sol.free_patches]
    assert all(c.value == 0.0 for c in s.coefficients)


def test_slider_moves_patch_along_its_axis(generated):
    src, obj = generated
    s = src.polycube
    P0 = positions(obj).copy()
    for i in (0, len(s.coefficients) // 2, len(s.coefficients) - 1):
        item = s.coefficients[i]
        item.value = 0.02
        P = positions(obj)
        D = P - P0
        moved = set(np.flatnonzero(np.abs(D).max(axis=1) > 1e-7).tolist())
        assert moved == patch_vertices(obj, item.patch)
        other = [a for a in range(3) if a != item.axis]
        assert np.abs(D[:, other]).max() < 1e-7
        assert np.allclose(np.abs(D[list(moved), item.axis]), 0.02, atol=1e-6)
        sol = addon_solution(src)
        c = np.zeros(len(s.coefficients))
        c[i] = 0.02
        assert np.allclose(P, sol.evaluate(c), atol=1e-6)
        item.value = 0.0
        assert np.allclose(positions(obj), P0, atol=1e-7)


def test_reset_returns_to_optimum(generated):
    src, obj = generated
    s = src.polycube
    P0 = positions(obj).copy()
    s.coefficients[0].value = 0.03
    s.coefficients[-1].value = -0.02
    assert not np.allclose(positions(obj), P0)
    finished(bpy.ops.polycube.reset_sliders)
    assert all(c.value == 0.0 for c in s.coefficients)
    assert np.allclose(positions(obj), P0, atol=1e-7)


def test_zero_arc_flags_invalid_and_make_valid(generated):
    src, obj = generated
    s = src.polycube
    sol = addon_solution(src)
    D = len(s.coefficients)
    L0 = np.asarray(sol.arc_lengths_for(np.zeros(D)))
    found = None
    for i in range(D):
        e = np.zeros(D)
        e[i] = 1.0
        dL = np.asarray(sol.arc_lengths_for(e)) - L0
        arcs = np.flatnonzero(np.abs(dL) > 0.5)
        if len(arcs):
            found = (i, int(arcs[0]), -L0[arcs[0]] / dL[arcs[0]])
            break
    assert found is not None
    i, arc, value = found
    s.coefficients[i].value = value
    assert not s.slider_valid and not s.valid
    assert "zero-length" in s.slider_message
    report = sol.check(np.eye(D)[i] * value)
    assert arc in [int(a) for a in report["zero_arcs"]]
    mi = np.empty(len(obj.data.polygons), dtype=np.int32)
    obj.data.polygons.foreach_get("material_index", mi)
    assert (mi == 3).any()
    finished(bpy.ops.polycube.make_valid)
    assert s.slider_valid and s.valid
    assert all(c.value == 0.0 for c in s.coefficients)
    mi = np.empty(len(obj.data.polygons), dtype=np.int32)
    obj.data.polygons.foreach_get("material_index", mi)
    assert (mi < 3).all()
    new = addon_solution(src)
    assert abs(np.asarray(new.arc_lengths)[arc]) >= s.solve.min_length - 1e-9


@pytest.mark.slow   # Make Valid from 30 along the first basis vector: about 15 s of solving
def test_make_valid_far_off_then_reset_reenables_the_meshers(generated):
    # Far off the valid region (the separation loop now takes even this shape to a valid
    # polycube) the meshers are greyed out until Make Valid; Make Valid then gives a valid
    # polycube the meshers take, and Reset returns to its valid optimal fit.
    src, obj = generated
    s = src.polycube
    P0 = positions(obj).copy()
    s.coefficients[0].value = 30.0
    assert not s.slider_valid
    assert not bpy.ops.polycube.parameterize.poll()
    res, msg = run(bpy.ops.polycube.quad_mesh)
    assert res == {'CANCELLED'} and "not valid" in msg
    finished(bpy.ops.polycube.make_valid)
    assert s.slider_valid and s.valid and bpy.ops.polycube.parameterize.poll()
    assert not np.allclose(positions(obj), P0)  # the shape Make Valid found, not the old fit
    assert run(bpy.ops.polycube.reset_sliders)[0] == {'FINISHED'}
    assert s.slider_valid and s.valid
    finished(bpy.ops.polycube.quad_mesh)
    assert s.quads.faces > 0 and s.quads.min_scaled_jacobian > 0
