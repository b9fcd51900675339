# Where the outputs go: the add-on's collection "Polycube", each output in its own place beside
# the source along x (never on it, never on another output), or on the source with the source
# hidden. The user's objects are never moved or changed.

import bpy
import numpy as np

from helpers import (finished, from_generator, mesh_object, output_shift, positions, run,
                     world_positions)
from test_generate import addon_solution


def make_outputs(src):
    """All four outputs of src (the hexes coarse)."""
    src.polycube.hex.cell_size = 0.1
    for op in (bpy.ops.polycube.generate, bpy.ops.polycube.parameterize,
               bpy.ops.polycube.quad_mesh, bpy.ops.polycube.hex_mesh):
        finished(op)
    s = src.polycube
    return [s.polycube_object, s.mesh.object, s.quads.object, s.hex.object]


def all_outputs(pc, **kw):
    """A small source with all four outputs."""
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1200, **kw)
    return src, make_outputs(src)


def snapshot(obj):
    return (np.array(obj.matrix_world), positions(obj).copy(),
            sorted(c.name for c in obj.users_collection), obj.hide_get())


def same(a, b):
    return (np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2:] == b[2:])


def x_interval(obj):
    W = world_positions(obj)
    return W[:, 0].min(), W[:, 0].max()


def test_outputs_stand_in_a_row_beside_the_source(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1200)
    src.location = (1.0, 2.0, -0.5)
    src.rotation_euler = (0.2, -0.4, 0.9)
    bpy.context.view_layer.update()
    before = snapshot(src)
    outputs = make_outputs(src)
    s = src.polycube
    assert same(snapshot(src), before)                       # the source did not move
    frame = addon_solution(src).frame_matrix
    shifts = [output_shift(src, o, local)[0] for o, local in
              zip(outputs, (frame, frame, None, None))]
    assert shifts == sorted(shifts)                          # polycube, mesh, quads, hexes
    # Nothing overlaps along x: not the source, not one another.
    spans = sorted([x_interval(src)] + [x_interval(o) for o in outputs])
    assert all(a[1] < b[0] for a, b in zip(spans, spans[1:])), spans
    coll = outputs[0].users_collection[0]
    assert coll.name == "Polycube" and coll in list(bpy.context.scene.collection.children)
    assert set(coll.objects) == set(outputs) and coll not in src.users_collection
    # Again: the same objects in the same places, nothing added.
    names = set(bpy.data.objects.keys())
    M = [np.array(o.matrix_world) for o in outputs]
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    assert set(bpy.data.objects.keys()) == names
    assert np.allclose(np.array(s.quads.object.matrix_world), M[2])


def test_on_the_source_hides_it(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1200)
    s = src.polycube
    s.placement = 'IN_PLACE'
    before = snapshot(src)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    pcobj = s.polycube_object
    assert src.hide_get() and not pcobj.hide_get()
    M = np.array(src.matrix_world)
    frame = np.asarray(addon_solution(src).frame_matrix)
    assert np.allclose(np.array(pcobj.matrix_world), M @ frame)
    assert run(bpy.ops.polycube.quad_mesh)[0] == {'FINISHED'}
    qobj = s.quads.object
    assert np.allclose(np.array(qobj.matrix_world), M)
    assert pcobj.hide_get() and not qobj.hide_get()      # one output at a time on the source
    assert np.array_equal(np.array(src.matrix_world), before[0])
    assert np.array_equal(positions(src), before[1]) and sorted(
        c.name for c in src.users_collection) == before[2]


def test_a_users_collection_named_polycube_is_left_alone(fresh, pc):
    mine = bpy.data.collections.new("Polycube")
    bpy.context.scene.collection.children.link(mine)
    stranger = mesh_object("stranger", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)])
    mine.objects.link(stranger)
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1200)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    pcobj = src.polycube.polycube_object
    assert set(mine.objects) == {stranger} and not mine.get("polycube_outputs")
    (ours,) = pcobj.users_collection
    assert ours != mine and ours.get("polycube_outputs") and ours.name.startswith("Polycube")


def test_deleted_collection_and_outputs_are_made_again(fresh, pc):
    src, outputs = all_outputs(pc)
    coll = outputs[0].users_collection[0]
    bpy.data.collections.remove(coll)                    # the objects stay, in no collection
    bpy.data.objects.remove(outputs[2])                  # the quads are gone
    assert src.polycube.quads.object is None
    for op in (bpy.ops.polycube.generate, bpy.ops.polycube.quad_mesh):
        finished(op)
    s = src.polycube
    coll = s.polycube_object.users_collection[0]
    assert coll.name == "Polycube" and list(s.quads.object.users_collection) == [coll]
    assert s.quads.object.name == src.name + "_quads"
