# Shared helpers of the Blender tests: building meshes from the seeded generator and driving
# operators the way a user does.

import os
import subprocess

import bpy
import numpy as np
import pytest


def pydata_object(name, verts, faces):
    """A new mesh object in the scene, active and selected, from lists of vertices and faces."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def mesh_object(name, V, F, seams=(), location=None):
    """A mesh object from triangle arrays, with the given vertex pairs marked as seams."""
    obj = pydata_object(name, np.asarray(V, dtype=np.float64).tolist(),
                        np.asarray(F, dtype=np.int64).tolist())
    if location is not None:
        obj.location = location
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


def finished(op, **kw):
    """Run an operator that must finish (the assertion says why it did not)."""
    res, msg = run(op, **kw)
    assert res == {'FINISHED'}, msg


# The operator of each mesher, by its settings group on Object.polycube.
MESHERS = {"quads": "quad_mesh", "hex": "hex_mesh"}


def mesher(group):
    return getattr(bpy.ops.polycube, MESHERS[group])


def meshed(pc, group, generate=True, **kw):
    """A source from the generator (kw), its polycube unless not `generate`, then the mesher of
    `group`: (source, truth, output object)."""
    src, truth = from_generator(pc, **kw)
    if generate:
        finished(bpy.ops.polycube.generate)
    finished(mesher(group))
    return src, truth, getattr(src.polycube, group).object


def again_replaces_without_orphans(src, group, option, values, suffix):
    """The mesher of `group` again at each of `values` of its `option`, then from its output
    and from the source in Edit Mode: always the same object <source><suffix>, no orphan mesh."""
    settings = getattr(src.polycube, group)
    out = settings.object
    for value in values:
        setattr(settings, option, value)
        finished(mesher(group))
        assert settings.object == out
    assert out.data.name == src.name + suffix
    assert [o.name for o in bpy.data.objects if o.name.startswith(src.name + suffix)] == \
        [out.name]
    assert len([m for m in bpy.data.meshes if m.users == 0]) == 0
    bpy.context.view_layer.objects.active = out
    finished(mesher(group))
    assert settings.object == out
    bpy.context.view_layer.objects.active = src
    bpy.ops.object.mode_set(mode='EDIT')
    finished(mesher(group))
    bpy.ops.object.mode_set(mode='OBJECT')


def refused_without_graph(pc, group):
    """The mesher of `group` on a source whose graph edges were cleared: refused, no output."""
    src, truth = from_generator(pc, genus=0, seed=1, target_triangles=1500)
    assert run(bpy.ops.polycube.clear_graph)[0] == {'FINISHED'}
    res, msg = run(mesher(group))
    assert res == {'CANCELLED'} and "No graph edges" in msg
    assert getattr(src.polycube, group).object is None


def refused_for_invalid_graph(pc, group):
    """The mesher of `group` on a source with a graph edge unmarked: refused, the problems
    stored, no output; returns the message."""
    src, truth = from_generator(pc, genus=0, seed=2, target_triangles=1500)
    me = src.data
    k = next(e.index for e in me.edges if e.use_seam)
    me.edges[k].use_seam = False
    res, msg = run(mesher(group))
    assert res == {'CANCELLED'} and "invalid graph" in msg
    s = src.polycube
    assert len(s.problems) > 0 and s.validated and not s.graph_ok
    assert getattr(s, group).object is None
    return msg


def refused_in_edit_mode_of_output(src, group):
    """The mesher of `group` while its output is in Edit Mode: refused; returns the message."""
    bpy.context.view_layer.objects.active = getattr(src.polycube, group).object
    bpy.ops.object.mode_set(mode='EDIT')
    res, msg = run(mesher(group))
    bpy.ops.object.mode_set(mode='OBJECT')
    assert res == {'CANCELLED'} and "Leave Edit Mode" in msg
    return msg


def move_source(src, scale=1.5):
    """Move, turn and scale `src` into the pose the moved-source tests share."""
    src.location = (0.3, -1.2, 2.0)
    src.rotation_euler = (0.3, 0.2, -0.7)
    src.scale = (scale, scale, scale)
    bpy.context.view_layer.update()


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


def quads(me):
    """#Q by 4 vertex ids; asserts every polygon is a quad."""
    sizes = np.empty(len(me.polygons), dtype=np.int64)
    me.polygons.foreach_get("loop_total", sizes)
    assert len(sizes) and (sizes == 4).all(), np.unique(sizes)
    loops = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("vertex_index", loops)
    return loops.reshape(-1, 4)


def output_quads(src, obj, suffix):
    """The quads of `obj`, asserting it is the output <source><suffix> of src, knows its source
    and stands beside it in the add-on's collection."""
    assert obj.name == src.name + suffix and obj.polycube.source_object == src
    output_shift(src, obj)
    return quads(obj.data)


def int_attribute(me, name):
    a = me.attributes[name]
    out = np.empty(len(a.data), dtype=np.int64)
    a.data.foreach_get("value", out)
    return out


def float_attribute(me, name):
    """A FLOAT attribute on the faces of `me`, as float64."""
    a = me.attributes[name]
    assert a.domain == 'FACE' and a.data_type == 'FLOAT'
    out = np.empty(len(a.data), dtype=np.float64)
    a.data.foreach_get("value", out)
    return out


def selected(coll):
    from polycube_shape_space import mesh_io
    return set(mesh_io.selected(coll).tolist())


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
    obj = pydata_object(name, verts, faces)
    me = obj.data
    P = np.asarray(verts)
    e = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", e)
    e = e.reshape(-1, 2)
    on_border = (np.abs(np.abs(P) - size / 2) < 1e-9).sum(axis=1) >= 2
    me.edges.foreach_set("use_seam", on_border[e[:, 0]] & on_border[e[:, 1]])
    me.update()
    return obj
