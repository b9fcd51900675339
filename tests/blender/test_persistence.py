# Constraints and slider values survive save and reopen; the Solution is rebuilt by
# re-solving with the stored frame, permutation and constraints. Undo.

import os

import bpy
import numpy as np
import pytest

from conftest import enable_addon
from helpers import from_generator, int_attribute, positions, run, select_only
from test_generate import addon_solution


def _cache():
    import polycube_shape_space.state as state
    return state._CACHE


@pytest.mark.parametrize("drop_cache", [False, True])
def test_save_reopen_and_move_slider(fresh, pc, tmp_path, drop_cache):
    src, truth = from_generator(pc, genus=1, seed=71, target_triangles=3000, smooth=0.2)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    obj = src.polycube.polycube_object
    arcs = int_attribute(obj.data, "arc")
    select_only(obj, edges=np.flatnonzero(arcs == 3))
    bpy.context.view_layer.objects.active = obj
    assert run(bpy.ops.polycube.constraint_length, mode='SCALE', factor=1.5)[0] == {'FINISHED'}
    src.polycube.coefficients[1].value = 0.015
    P_before = positions(obj).copy()
    offsets_before = np.asarray(addon_solution(src).offsets).copy()
    name = src.name
    path = str(tmp_path / "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_empty=True)
    enable_addon()
    if drop_cache:   # a new Blender session: the Solution is not in memory
        _cache().clear()
    bpy.ops.wm.open_mainfile(filepath=path)
    enable_addon()
    src = bpy.data.objects[name]
    obj = src.polycube.polycube_object
    s = src.polycube
    assert obj is not None and obj.polycube.source_object == src
    assert len(s.coefficients) == s.dimension == truth["patches"] - 3
    assert abs(s.coefficients[1].value - 0.015) < 1e-7
    assert len(s.constraints) == 1 and s.constraints[0].arc == 3
    assert (s.nodes, s.arcs, s.patches) == (truth["nodes"], truth["arcs"], truth["patches"])
    assert np.allclose(positions(obj), P_before, atol=1e-7)
    # Move a slider again: rebuilds the Solution when needed, deterministically.
    bpy.context.view_layer.objects.active = src
    s.coefficients[2].value = -0.01
    assert s.slider_message == "" or s.slider_valid is False
    sol = addon_solution(src)
    assert np.allclose(np.asarray(sol.offsets), offsets_before, atol=1e-9)
    c = np.zeros(s.dimension)
    c[1], c[2] = 0.015, -0.01
    assert np.allclose(positions(obj), sol.evaluate(c), atol=1e-6)
    # Generate honours the stored constraint.
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert abs(addon_solution(src).arc_lengths[3] - s.constraints[0].length) < 1e-5


def test_operators_are_one_undo_step_and_source_unchanged(fresh, pc):
    import polycube_shape_space.operators as ops
    for cls in ops._classes:
        assert {'REGISTER', 'UNDO'} <= set(cls.bl_options), cls.__name__
    src, truth = from_generator(pc, genus=0, seed=72, target_triangles=2000)
    before = positions(src).copy()
    seam0 = np.zeros(len(src.data.edges), dtype=bool)
    src.data.edges.foreach_get("use_seam", seam0)
    assert run(bpy.ops.polycube.validate)[0] == {'FINISHED'}
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    src.polycube.coefficients[0].value = 0.02
    assert run(bpy.ops.polycube.make_valid)[0] == {'FINISHED'}
    assert run(bpy.ops.polycube.reset_sliders)[0] == {'FINISHED'}
    assert np.array_equal(positions(src), before)
    seam = np.zeros(len(src.data.edges), dtype=bool)
    src.data.edges.foreach_get("use_seam", seam)
    assert np.array_equal(seam, seam0)
    # Undo needs a window in most builds; in background mode it may be unavailable.
    try:
        bpy.ops.ed.undo()
    except RuntimeError:
        pytest.skip("ed.undo is not available in background mode (checked bl_options instead)")
