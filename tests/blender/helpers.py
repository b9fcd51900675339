# Shared helpers of the Blender tests: building meshes from the seeded generator and driving
# operators the way a user does.

import bpy
import numpy as np


def mesh_object(name, V, F, seams=(), location=None):
    """A mesh object from triangle arrays, with the given vertex pairs marked as seams."""
    me = bpy.data.meshes.new(name)
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    me.from_pydata(V.tolist(), [], F.tolist())
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    if location is not None:
        obj.location = location
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    set_seams(obj, seams)
    return obj


def edge_index(me):
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    e = e.reshape(-1, 2)
    return {(int(min(a, b)), int(max(a, b))): i for i, (a, b) in enumerate(e)}


def set_seams(obj, seams):
    me = obj.data
    idx = edge_index(me)
    flags = np.zeros(len(me.edges), dtype=bool)
    for a, b in np.asarray(seams, dtype=np.int64).reshape(-1, 2):
        flags[idx[(int(min(a, b)), int(max(a, b)))]] = True
    me.edges.foreach_set("use_seam", flags)
    me.update()


def from_generator(pc, name="shape", **kw):
    r = pc.random_polycube(**kw)
    return mesh_object(name, r["V"], r["F"], r["seams"]), r


def run(op, **kw):
    """Run an operator; returns (result set, error message or '')."""
    try:
        return op(**kw), ""
    except RuntimeError as exc:
        return {'CANCELLED'}, str(exc)


def positions(obj):
    co = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def world_positions(obj):
    M = np.array(obj.matrix_world, dtype=np.float64)
    P = positions(obj)
    return P @ M[:3, :3].T + M[:3, 3]


def int_attribute(me, name):
    a = me.attributes[name]
    out = np.empty(len(a.data), dtype=np.int64)
    a.data.foreach_get("value", out)
    return out


def selected(coll):
    s = np.zeros(len(coll), dtype=bool)
    coll.foreach_get("select", s)
    return set(np.flatnonzero(s).tolist())


def set_coefficient(src, i, value):
    src.polycube.coefficients[i].value = value


def select_only(coll, ids):
    s = np.zeros(len(coll), dtype=bool)
    s[list(ids)] = True
    coll.foreach_set("select", s)
