# Parameterize: the polycube mesh <source>_polycube_mesh, its shape key "Polycube" (0 = the
# source shape, 1 = on the polycube's face planes), the UV map "Polycube" (one island per
# patch, no overlaps, no flipped triangles), quality figures, persistence and failure modes.

import bpy
import numpy as np
import pytest

from conftest import enable_addon
from helpers import (edge_index, evaluated_positions, finished, from_generator, int_attribute,
                     loop_triangles, move_source, output_shift, positions, quad_cube, run, uv_map,
                     world_extent, world_positions)
from test_generate import addon_solution, diag


def parameterized(pc, genus=1, seed=21, **kw):
    kw.setdefault("target_triangles", 3000)
    src, truth = from_generator(pc, genus=genus, seed=seed, **kw)
    finished(bpy.ops.polycube.generate)
    finished(bpy.ops.polycube.parameterize)
    return src, truth, src.polycube.mesh.object


def key(obj):
    return obj.data.shape_keys.key_blocks["Polycube"]


def at_value(obj, value):
    key(obj).value = value
    return evaluated_positions(obj)


def world(obj, P):
    M = np.array(obj.matrix_world, dtype=np.float64)
    return P @ M[:3, :3].T + M[:3, 3]


def face_planes(pcobj, patch_axis):
    """Offset of every patch along its axis, read from the polycube object's vertices."""
    P = positions(pcobj)
    patch = int_attribute(pcobj.data, "patch")
    planes = {}
    for poly, p in zip(pcobj.data.polygons, patch):
        c = P[list(poly.vertices), int(patch_axis[p])]
        assert np.ptp(c) < 1e-6 * diag(P)
        planes[int(p)] = float(c.mean())
    return planes


def check_on_polycube(src, mobj, P1):
    """Every triangle at value 1 lies in the plane of its patch's face of the polycube."""
    sol = addon_solution(src)
    pcobj = src.polycube.polycube_object
    planes = face_planes(pcobj, sol.patch_axis)
    tris, _, tri_poly = loop_triangles(mobj.data)
    patch = int_attribute(mobj.data, "patch")[tri_poly]
    axis = np.asarray(sol.patch_axis)[patch]
    c = P1[tris, axis[:, None]]                              # #T by 3 along the patch axis
    target = np.array([planes[int(p)] for p in patch])
    d = diag(positions(pcobj))
    assert np.abs(c - target[:, None]).max() < 1e-5 * d
    assert set(planes) == set(int(p) for p in patch)        # every face is covered


def check_uv(mobj):
    me = mobj.data
    uv = uv_map(me, "Polycube")
    assert np.all(uv >= -1e-6) and np.all(uv <= 1 + 1e-6)
    tris, loops, tri_poly = loop_triangles(me)
    t = uv[loops]                                            # #T by 3 by 2
    e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert (area > 0).all(), "%d UV triangles with area <= 0" % int((area <= 0).sum())
    # One island per patch; the islands' bounding boxes do not overlap.
    patch = int_attribute(me, "patch")[tri_poly]
    boxes = []
    for p in np.unique(patch):
        q = t[patch == p].reshape(-1, 2)
        boxes.append((q.min(0), q.max(0)))
    lo = np.array([b[0] for b in boxes])
    hi = np.array([b[1] for b in boxes])
    overlap = ((lo[:, None, :] < hi[None, :, :] - 1e-7) &
               (lo[None, :, :] < hi[:, None, :] - 1e-7)).all(axis=2)
    np.fill_diagonal(overlap, False)
    assert not overlap.any(), np.argwhere(overlap)[:5]
    return uv


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_polycube_mesh_shape_key_and_uv(fresh, pc, genus):
    src, truth, mobj = parameterized(pc, genus=genus, seed=21 + genus)
    s = src.polycube
    assert mobj is not None and mobj.name == src.name + "_polycube_mesh"
    assert mobj.polycube.source_object == src
    assert s.mesh.inverted == 0 and s.mesh.degenerate == 0
    assert len(mobj.data.vertices) == len(src.data.vertices) + s.mesh.split_vertices
    if s.mesh.split_vertices:   # triangulated copy with appended vertices
        assert len(mobj.data.polygons) == len(mobj.data.loops) // 3
    else:
        assert len(mobj.data.polygons) == len(src.data.polygons)
    assert [k.name for k in mobj.data.shape_keys.key_blocks] == ["Basis", "Polycube"]
    # Beside the polycube (the next place along x), in the polycube's frame.
    frame = addon_solution(src).frame_matrix
    shift = output_shift(src, mobj, frame)
    assert shift[0] - output_shift(src, s.polycube_object, frame)[0] > world_extent(src)[0]
    # Value 0: the source shape (its first #V vertices are the source's, in world space).
    bpy.context.view_layer.update()
    P0 = at_value(mobj, 0.0)
    W0 = world(mobj, P0) - shift
    Ws = world_positions(src)
    n = len(src.data.vertices)
    assert np.abs(W0[:n] - Ws).max() < 1e-5 * diag(Ws)
    # Value 1: on the polycube's face planes.
    P1 = at_value(mobj, 1.0)
    check_on_polycube(src, mobj, P1)
    check_uv(mobj)
    # Quality figures.
    assert s.mesh.dirichlet_mean >= 4 - 1e-6 and s.mesh.dirichlet_max >= s.mesh.dirichlet_mean
    assert s.mesh.area_ratio_mean >= 1 - 1e-6
    assert s.mesh.area_ratio_max >= s.mesh.area_ratio_mean - 1e-9
    assert not s.mesh.stale
    assert "0 inverted, 0 degenerate" in s.status


def test_deformed_mesh_moved_source(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=33, target_triangles=3000, smooth=0.3,
                                noise=0.1)
    move_source(src)
    before = positions(src).copy()
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    finished(bpy.ops.polycube.parameterize)
    mobj = src.polycube.mesh.object
    n = len(src.data.vertices)
    Ws = world_positions(src)
    shift = output_shift(src, mobj, addon_solution(src).frame_matrix)
    assert np.abs(world(mobj, at_value(mobj, 0.0))[:n] - shift - Ws).max() < 1e-5 * diag(Ws)
    check_on_polycube(src, mobj, at_value(mobj, 1.0))
    check_uv(mobj)
    assert np.array_equal(positions(src), before)


def test_quad_mesh_keeps_its_polygons(fresh, pc):
    src = quad_cube(n=4)
    finished(bpy.ops.polycube.generate)
    assert src.polycube.patches == 6
    finished(bpy.ops.polycube.parameterize)
    mobj = src.polycube.mesh.object
    assert src.polycube.mesh.split_vertices == 0
    assert len(mobj.data.vertices) == len(src.data.vertices)
    assert len(mobj.data.polygons) == len(src.data.polygons)
    sizes = np.empty(len(mobj.data.polygons), dtype=np.int64)
    mobj.data.polygons.foreach_get("loop_total", sizes)
    assert (sizes == 4).all()
    # Graph edges stay seams on the copy (UV island borders), and sharp (polycube edges).
    def seam_pairs(me, attr=None):
        flags = np.zeros(len(me.edges), dtype=bool)
        if attr is None:
            me.edges.foreach_get("use_seam", flags)
        else:
            me.attributes[attr].data.foreach_get("value", flags)
        index = edge_index(me)
        return {k for k, i in index.items() if flags[i]}
    assert len(seam_pairs(src.data)) == 12 * 4
    assert seam_pairs(mobj.data) == seam_pairs(src.data)
    assert seam_pairs(mobj.data, "sharp_edge") == seam_pairs(src.data)
    check_on_polycube(src, mobj, at_value(mobj, 1.0))
    check_uv(mobj)


def test_parameterize_again_replaces_the_copy(fresh, pc):
    src, truth, mobj = parameterized(pc, genus=0, seed=5)
    key(mobj).value = 0.3
    finished(bpy.ops.polycube.parameterize)
    assert src.polycube.mesh.object == mobj
    assert [k.name for k in mobj.data.shape_keys.key_blocks] == ["Basis", "Polycube"]
    assert list(mobj.data.uv_layers.keys()) == ["Polycube"]
    assert len([o for o in bpy.data.objects if o.name.startswith(src.name + "_polycube_mesh")]) \
        == 1
    assert len([m for m in bpy.data.meshes if m.users == 0]) == 0


def test_slider_values_are_followed_and_mark_stale(fresh, pc):
    src, truth, mobj = parameterized(pc, genus=1, seed=51, smooth=0.2)
    s = src.polycube
    s.coefficients[0].value = 0.01
    assert s.slider_valid, s.slider_message
    assert s.mesh.stale
    finished(bpy.ops.polycube.parameterize)
    assert not s.mesh.stale
    # The copy lies on the polycube as the sliders show it.
    check_on_polycube(src, mobj, at_value(mobj, 1.0))
    assert abs(s.coefficients[0].value - 0.01) < 1e-9   # sliders left alone


def test_from_the_polycube_objects_and_edit_mode(fresh, pc):
    src, truth, mobj = parameterized(pc, genus=0, seed=6)
    for active in (src.polycube.polycube_object, mobj):
        bpy.context.view_layer.objects.active = active
        finished(bpy.ops.polycube.parameterize)
        assert src.polycube.mesh.object == mobj
    # The source in Edit Mode is read through its edit-mesh.
    bpy.context.view_layer.objects.active = src
    bpy.ops.object.mode_set(mode='EDIT')
    finished(bpy.ops.polycube.parameterize)
    bpy.ops.object.mode_set(mode='OBJECT')
    # The copy in Edit Mode is not replaced under the user's hands.
    bpy.context.view_layer.objects.active = mobj
    bpy.ops.object.mode_set(mode='EDIT')
    res, msg = run(bpy.ops.polycube.parameterize)
    assert res == {'CANCELLED'} and "Leave Edit Mode" in msg
    bpy.ops.object.mode_set(mode='OBJECT')


def test_save_reopen_keeps_copy_shape_key_and_uv(fresh, pc, tmp_path):
    src, truth, mobj = parameterized(pc, genus=1, seed=71)
    key(mobj).value = 0.5
    uv = uv_map(mobj.data, "Polycube").copy()
    P1 = at_value(mobj, 1.0)
    key(mobj).value = 0.5
    quality = (src.polycube.mesh.dirichlet_mean, src.polycube.mesh.area_ratio_max)
    name, mname = src.name, mobj.name
    path = str(tmp_path / "param.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_empty=True)
    enable_addon()
    bpy.ops.wm.open_mainfile(filepath=path)
    enable_addon()
    src = bpy.data.objects[name]
    mobj = src.polycube.mesh.object
    assert mobj is not None and mobj.name == mname and mobj.polycube.source_object == src
    assert abs(key(mobj).value - 0.5) < 1e-7
    assert np.allclose(uv_map(mobj.data, "Polycube"), uv, atol=1e-7)
    assert np.allclose(at_value(mobj, 1.0), P1, atol=1e-6)
    assert (src.polycube.mesh.inverted, src.polycube.mesh.degenerate) == (0, 0)
    assert (src.polycube.mesh.dirichlet_mean, src.polycube.mesh.area_ratio_max) == quality
    # And Parameterize works again after the reopen (Solution rebuilt).
    bpy.context.view_layer.objects.active = src
    finished(bpy.ops.polycube.parameterize)


# ---------------------------------------------------------------------------------------------
# Failure modes: clear messages, nothing half-written

def test_before_generate(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=1, target_triangles=1500)
    res, msg = run(bpy.ops.polycube.parameterize)
    assert res == {'CANCELLED'} and "Generate" in msg
    assert src.polycube.mesh.object is None


def test_sliders_outside_the_valid_region(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=51, target_triangles=3000, smooth=0.2)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    s = src.polycube
    s.coefficients[0].value = 0.5
    assert not s.slider_valid
    res, msg = run(bpy.ops.polycube.parameterize)
    assert res == {'CANCELLED'} and "not valid" in msg and "valid region" in msg
    assert "Make Valid" in msg
    assert s.mesh.object is None
    assert run(bpy.ops.polycube.reset_sliders)[0] == {'FINISHED'}
    finished(bpy.ops.polycube.parameterize)


def test_mesh_changed_since_generate(fresh, pc):
    src, truth, mobj = parameterized(pc, genus=0, seed=83)
    P = at_value(mobj, 1.0).copy()
    src.data.vertices[0].co.x += 0.01
    src.data.update()
    res, msg = run(bpy.ops.polycube.parameterize)
    assert res == {'CANCELLED'} and "changed since the last Generate" in msg
    assert np.array_equal(at_value(mobj, 1.0), P)     # the old copy is left alone
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert src.polycube.mesh.stale
    finished(bpy.ops.polycube.parameterize)


def test_polycube_object_deleted(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=84, target_triangles=1500)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    bpy.data.objects.remove(src.polycube.polycube_object)
    bpy.context.view_layer.objects.active = src
    res, msg = run(bpy.ops.polycube.parameterize)
    assert res == {'CANCELLED'} and "Generate" in msg


def test_modifiers_use_the_base_mesh(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=85, target_triangles=1500)
    src.modifiers.new("Subdivision", 'SUBSURF')
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    finished(bpy.ops.polycube.parameterize)
    assert "base mesh" in src.polycube.status
    assert len(src.polycube.mesh.object.data.vertices) == \
        len(src.data.vertices) + src.polycube.mesh.split_vertices
