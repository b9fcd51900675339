# Shared helpers of the Blender tests: building meshes from the seeded generator and driving
# operators the way a user does.

import os
import subprocess

import bpy
import numpy as np
import pytest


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


def cgal_object(pc, tmp_path, name):
    """A mesh object of data/meshes/<name>.off from Debian's libcgal-demo (real meshes)."""
    archive = "/usr/share/doc/libcgal-demo/data.tar.gz"
    if not os.path.exists(archive):
        pytest.fail("libcgal-demo is not installed (.ci/setup installs it)")
    member = "data/meshes/%s.off" % name
    subprocess.run(["tar", "xzf", archive, "-C", str(tmp_path), member], check=True)
    m = pc.read_mesh(str(tmp_path / member))
    return mesh_object(name, m["V"], m["F"])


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


def world_extent(obj):
    """Extent of obj's vertices along world x, y, z."""
    W = world_positions(obj)
    return W.max(0) - W.min(0)


def output_shift(src, obj, local=None):
    """The world translation that takes `obj`, an output of `src` whose coordinates `local`
    (4x4, default identity) maps to the source's, from the source's place to its own. Asserts
    that it is only that: along +x, farther than the source is wide (never on the source), and
    that obj is in the add-on's collection "Polycube" and nowhere else."""
    M = np.array(obj.matrix_world, dtype=np.float64)
    S = np.array(src.matrix_world, dtype=np.float64)
    if local is not None:
        S = S @ np.asarray(local, dtype=np.float64)
    T = M @ np.linalg.inv(S)
    scale = np.abs(S[:3, :3]).max()
    assert np.allclose(T[:3, :3], np.eye(3), atol=1e-6), T
    assert np.allclose(T[1:3, 3], 0, atol=1e-6 * scale), T
    assert T[0, 3] > world_extent(src)[0], (T[0, 3], world_extent(src))
    assert [c.get("polycube_outputs") for c in obj.users_collection] == [True]
    return T[:3, 3]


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


def select_only(obj, edges=(), faces=()):
    """Select exactly these edges / faces of obj (Object Mode). Writing MeshEdge.select
    crashes bpy 5.0.1 as a module, so go through bmesh like the add-on does."""
    import bmesh
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    edges, faces = set(int(e) for e in edges), set(int(f) for f in faces)
    bm.edges.ensure_lookup_table()
    bm.faces.ensure_lookup_table()
    verts = {v.index for e in edges for v in bm.edges[e].verts}
    verts |= {v.index for f in faces for v in bm.faces[f].verts}
    # Assigning select=False to an edge or face also deselects its vertices: clear first.
    for seq in (bm.faces, bm.edges, bm.verts):
        for x in seq:
            x.select = False
    bm.verts.ensure_lookup_table()
    for v in verts:
        bm.verts[v].select = True
    for e in edges:
        bm.edges[e].select = True
    for f in faces:
        bm.faces[f].select = True
    bm.to_mesh(obj.data)
    bm.free()


def evaluated_positions(obj, depsgraph=None):
    """Vertex positions of obj after shape keys and modifiers (local coordinates)."""
    bpy.context.view_layer.update()
    dg = depsgraph or bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    me = ev.to_mesh()
    try:
        return positions_of_mesh(me)
    finally:
        ev.to_mesh_clear()


def positions_of_mesh(me):
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def loop_triangles(me):
    """(#T by 3 vertex ids, #T by 3 loop ids, #T polygon ids) of the mesh's triangulation."""
    me.calc_loop_triangles()
    t = len(me.loop_triangles)
    v = np.empty(t * 3, dtype=np.int64)
    me.loop_triangles.foreach_get("vertices", v)
    lo = np.empty(t * 3, dtype=np.int64)
    me.loop_triangles.foreach_get("loops", lo)
    p = np.empty(t, dtype=np.int64)
    me.loop_triangles.foreach_get("polygon_index", p)
    return v.reshape(-1, 3), lo.reshape(-1, 3), p


def uv_map(me, name):
    uv = np.empty(len(me.loops) * 2)
    me.uv_layers[name].data.foreach_get("uv", uv)
    return uv.reshape(-1, 2)


def quad_cube(name="quads", n=4, size=2.0):
    """A closed cube of n x n quads per side, seams on its 12 edges. Every quad is split by
    Blender along its 0-2 diagonal; the loops of the corner cells start so that this diagonal
    runs from the corner inward (no chord: the copy keeps the quads)."""
    index = {}
    verts = []

    def vid(p):
        if p not in index:
            index[p] = len(verts)
            verts.append(tuple(size * (c / n - 0.5) for c in p))
        return index[p]

    faces = []
    # (origin, du, dv) per side with du x dv pointing outward.
    sides = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for high in (0, 1):
            o = [0, 0, 0]
            o[axis] = n * high
            du, dv = [0, 0, 0], [0, 0, 0]
            du[u], dv[v] = 1, 1
            if not high:
                du, dv = dv, du
            sides.append((o, du, dv))
    for o, du, dv in sides:
        def pt(i, j):
            return vid(tuple(o[k] + i * du[k] + j * dv[k] for k in range(3)))
        for i in range(n):
            for j in range(n):
                q = [pt(i, j), pt(i + 1, j), pt(i + 1, j + 1), pt(i, j + 1)]
                if (i, j) in ((n - 1, 0), (0, n - 1)):
                    q = q[1:] + q[:1]
                faces.append(q)
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    P = np.asarray(verts)
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    e = e.reshape(-1, 2)
    on_border = (np.abs(np.abs(P) - size / 2) < 1e-9).sum(axis=1) >= 2
    me.edges.foreach_set("use_seam", on_border[e[:, 0]] & on_border[e[:, 1]])
    me.update()
    return obj
