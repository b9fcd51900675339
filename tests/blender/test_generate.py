# Generate Polycube: counts, the polycube object (faces, attributes, colours, transform,
# axis-aligned local coordinates), its fit to the source (beside it) and the source left
# untouched.

import math

import bpy
import numpy as np
import pytest

from helpers import (finished, from_generator, int_attribute, mesh_object, move_source,
                     output_shift, positions, run, world_positions)


def diag(V):
    V = np.asarray(V)
    return float(np.linalg.norm(V.max(0) - V.min(0)))


def addon_solution(src):
    import polycube_shape_space.state as state
    entry, msg = state.get_solution(src)
    assert entry is not None, msg
    return entry["solution"]


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_generate_counts_and_object(fresh, pc, genus):
    src, truth = from_generator(pc, genus=genus, seed=21 + genus, target_triangles=3000)
    finished(bpy.ops.polycube.generate)
    s = src.polycube
    assert (s.nodes, s.arcs, s.patches) == (truth["nodes"], truth["arcs"], truth["patches"])
    assert (s.genus, s.inner_loops, s.dimension) == (truth["genus"], truth["inner_loops"],
                                                      truth["patches"] - 3)
    assert s.valid
    obj = s.polycube_object
    assert obj is not None and obj.name == src.name + "_polycube"
    assert obj.polycube.source_object == src
    sol = addon_solution(src)
    output_shift(src, obj, sol.frame_matrix)     # beside the source, in the collection
    me = obj.data
    assert len(me.vertices) == truth["nodes"]
    assert len(me.polygons) == len(sol.polygons)
    # Every element traces back to the graph.
    patch = int_attribute(me, "patch")
    assert set(patch.tolist()) == set(range(truth["patches"]))
    arc = int_attribute(me, "arc")
    assert set(arc[arc >= 0].tolist()) == set(range(truth["arcs"]))
    assert len(me.edges) >= truth["arcs"]
    if truth["inner_loops"] == 0:
        assert (arc >= 0).all()
    # Colours by axis: attribute and material per face.
    col = np.empty(len(me.polygons) * 4, dtype=np.float32)
    me.attributes["axis_color"].data.foreach_get("color", col)
    col = col.reshape(-1, 4)
    axis = np.asarray(sol.patch_axis)[patch]
    assert (np.argmax(col[:, :3], axis=1) == axis).all()
    mi = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("material_index", mi)
    assert (mi == axis).all()
    assert [m.name for m in me.materials][:3] == ["Polycube X", "Polycube Y", "Polycube Z"]


def test_generate_on_inward_faces_says_so_and_leaves_the_mesh(fresh, pc):
    r = pc.random_polycube(genus=1, seed=22, target_triangles=3000)
    src, _ = from_generator(pc, genus=1, seed=22, target_triangles=3000)
    inward = mesh_object("inward", r["V"], r["F"][:, ::-1].copy(), r["seams"])
    before = [tuple(p.vertices) for p in inward.data.polygons]
    res, msg = run(bpy.ops.polycube.generate)  # the active object: the inward one
    assert res == {'FINISHED'}, msg
    s = inward.polycube
    assert s.valid and "inward" in s.status
    assert [tuple(p.vertices) for p in inward.data.polygons] == before
    # The same polycube as from the outward mesh.
    bpy.context.view_layer.objects.active = src
    finished(bpy.ops.polycube.generate)
    assert "inward" not in src.polycube.status
    a, b = addon_solution(src), addon_solution(inward)
    assert np.allclose(np.asarray(a.node_positions), np.asarray(b.node_positions), atol=1e-9)


@pytest.mark.parametrize("genus", [0, 1])
def test_local_edges_axis_aligned_and_faces_planar(fresh, pc, genus):
    src, truth = from_generator(pc, genus=genus, seed=31, target_triangles=3000,
                                smooth=0.3, noise=0.1)
    finished(bpy.ops.polycube.generate)
    obj = src.polycube.polycube_object
    P = positions(obj)
    d = diag(P)
    E = np.empty(len(obj.data.edges) * 2, dtype=np.int64)
    obj.data.edges.foreach_get("vertices", E)
    E = E.reshape(-1, 2)
    arc = int_attribute(obj.data, "arc")
    D = np.abs(P[E[arc >= 0, 1]] - P[E[arc >= 0, 0]])
    # Exactly one non-zero component per arc edge.
    assert ((D > 1e-6 * d).sum(axis=1) == 1).all()
    sol = addon_solution(src)
    for poly, p in zip(obj.data.polygons, int_attribute(obj.data, "patch")):
        a = int(sol.patch_axis[p])
        c = P[list(poly.vertices), a]
        assert np.ptp(c) < 1e-6 * d


def test_fit_matches_source_nodes(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=41, target_triangles=3000)
    move_source(src)
    before = positions(src).copy()
    finished(bpy.ops.polycube.generate)
    obj = src.polycube.polycube_object
    bpy.context.view_layer.update()
    node_vertex = int_attribute(obj.data, "node_vertex")
    W = world_positions(obj) - output_shift(src, obj, addon_solution(src).frame_matrix)
    Ws = world_positions(src)[node_vertex]
    err = np.linalg.norm(W - Ws, axis=1).max()
    assert err < 1e-6 * diag(world_positions(src)), err
    # The corner positions of the generator are the truth for an undeformed input.
    assert set(node_vertex.tolist()) == set(int(v) for v in truth["corner_vertices"])
    # The source mesh is untouched.
    assert np.array_equal(before, positions(src))


def test_generate_updates_existing_object(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=3, target_triangles=2000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    obj = src.polycube.polycube_object
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert src.polycube.polycube_object == obj
    assert len([o for o in bpy.data.objects if o.name.startswith(src.name + "_polycube")]) == 1


def test_generate_from_polycube_object_uses_its_source(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=4, target_triangles=2000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    obj = src.polycube.polycube_object
    bpy.context.view_layer.objects.active = obj
    finished(bpy.ops.polycube.generate)
    assert src.polycube.polycube_object == obj
    assert obj.polycube.polycube_object is None


def test_generate_invalid_graph_lists_problems(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=8, target_triangles=2000)
    me = src.data
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    seam[np.flatnonzero(seam)[:1]] = False
    me.edges.foreach_set("use_seam", seam)
    res, msg = run(bpy.ops.polycube.generate)
    assert res == {'CANCELLED'} and "Cannot generate" in msg
    assert len(src.polycube.problems) > 0
    assert src.polycube.polycube_object is None


def test_user_objects_with_output_names_are_never_taken_over(fresh, pc):
    """Objects the user made and happened to name like the outputs keep their geometry; the
    outputs get fresh objects (Blender adds a suffix)."""
    src, _ = from_generator(pc, genus=0, seed=27, target_triangles=1500)
    mine = {}
    for suffix in ("_polycube", "_polycube_mesh", "_quads"):
        obj = mesh_object(src.name + suffix, [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)])
        mine[suffix] = (obj, obj.data, positions(obj).copy())
        obj.select_set(False)
    bpy.context.view_layer.objects.active = src
    src.select_set(True)
    for op in (bpy.ops.polycube.generate, bpy.ops.polycube.parameterize, bpy.ops.polycube.quad_mesh):
        finished(op)
    s = src.polycube
    outputs = {"_polycube": s.polycube_object, "_polycube_mesh": s.mesh.object,
               "_quads": s.quads.object}
    for suffix, (obj, me, V) in mine.items():
        assert outputs[suffix] is not None and outputs[suffix] != obj, suffix
        assert obj.data == me and np.array_equal(positions(obj), V), suffix
