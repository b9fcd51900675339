# bpy <-> numpy conversion only: no geometry here. Every function takes the data it works on
# (never the global context); arrays are read with foreach_get and written with foreach_set.

import hashlib

import bmesh
import numpy as np


# ---------------------------------------------------------------------------------------------
# Reading

def sync_from_edit_mode(obj):
    """In Edit Mode the mesh data is stale until written back from the edit-mesh."""
    if obj.mode == 'EDIT':
        obj.update_from_editmode()


def edge_pairs(mesh):
    """#E by 2 vertex ids of each mesh edge (int64)."""
    e = np.empty(len(mesh.edges) * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", e)
    return e.reshape(-1, 2).astype(np.int64)


def read_source(obj):
    """V #V by 3 float64, F #T by 3 int32 (loop triangles), tri_polygon #T polygon of each
    triangle, tri_loops #T by 3 loop of each corner, seams #S by 2 int32 vertex pairs, edges
    #E by 2, seam_edges #S edge ids."""
    sync_from_edit_mode(obj)
    mesh = obj.data
    n = len(mesh.vertices)
    V = np.empty(n * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", V)
    mesh.calc_loop_triangles()
    t = len(mesh.loop_triangles)
    F = np.empty(t * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", F)
    tri_polygon = np.empty(t, dtype=np.int32)
    mesh.loop_triangles.foreach_get("polygon_index", tri_polygon)
    tri_loops = np.empty(t * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    edges = edge_pairs(mesh)
    seam = np.zeros(len(mesh.edges), dtype=bool)
    mesh.edges.foreach_get("use_seam", seam)
    seam_edges = np.flatnonzero(seam)
    seams = edges[seam_edges].astype(np.int32).reshape(-1, 2)
    return {
        "V": V.reshape(-1, 3), "F": F.reshape(-1, 3), "tri_polygon": tri_polygon,
        "tri_loops": tri_loops.reshape(-1, 3),
        "edges": edges, "seams": np.ascontiguousarray(seams), "seam_edges": seam_edges,
        "num_polygons": len(mesh.polygons),
    }


def fingerprint(data):
    """Hash of positions, triangles and seams: tells whether the mesh changed."""
    h = hashlib.sha1()
    for key in ("V", "F", "seams"):
        a = np.ascontiguousarray(data[key])
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def edge_ids_of_pairs(edges, pairs):
    """Edge index of each vertex pair (either order), -1 where the pair is no edge."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0 or len(edges) == 0:
        return np.full(len(pairs), -1, dtype=np.int64)
    base = int(max(edges.max(), pairs.max())) + 1
    keys = np.minimum(edges[:, 0], edges[:, 1]) * base + np.maximum(edges[:, 0], edges[:, 1])
    order = np.argsort(keys)
    skeys = keys[order]
    q = np.minimum(pairs[:, 0], pairs[:, 1]) * base + np.maximum(pairs[:, 0], pairs[:, 1])
    pos = np.clip(np.searchsorted(skeys, q), 0, len(skeys) - 1)
    return np.where(skeys[pos] == q, order[pos], -1)


def read_int_attribute(obj, name, domain):
    """Integer attribute of obj's mesh on 'POINT' / 'EDGE' / 'FACE', None if missing."""
    return _read_attribute(obj, name, domain, 'INT')


def read_float_attribute(obj, name, domain):
    """Float attribute of obj's mesh on 'POINT' / 'EDGE' / 'FACE', None if missing."""
    return _read_attribute(obj, name, domain, 'FLOAT')


def _read_attribute(obj, name, domain, data_type):
    # In Edit Mode attributes live in the edit-mesh, so they are read through bmesh.
    dtype = np.int32 if data_type == 'INT' else np.float64
    if obj.mode == 'EDIT':
        bm = bmesh.from_edit_mesh(obj.data)
        seq = {'POINT': bm.verts, 'EDGE': bm.edges, 'FACE': bm.faces}[domain]
        layer = (seq.layers.int if data_type == 'INT' else seq.layers.float).get(name)
        if layer is None:
            return None
        return np.fromiter((x[layer] for x in seq), dtype=dtype, count=len(seq))
    mesh = obj.data
    attr = mesh.attributes.get(name)
    if attr is None or attr.domain != domain or attr.data_type != data_type:
        return None
    out = np.empty(len(attr.data), dtype=dtype)
    attr.data.foreach_get("value", out)
    return out


def selected(collection):
    sel = np.zeros(len(collection), dtype=bool)
    collection.foreach_get("select", sel)
    return np.flatnonzero(sel)


def read_polygons(mesh):
    """(loop_vertices #L int32, sizes #P int32): the polygons of `mesh` as flat loop arrays."""
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", sizes)
    return loops, sizes


def read_positions(mesh):
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


# ---------------------------------------------------------------------------------------------
# Writing

def build_polygon_mesh(mesh, positions, polygons, flat=True):
    """Replace the geometry of `mesh` by vertices `positions` (#N by 3) and the polygons
    (list of vertex id arrays). Edges are derived from the polygons."""
    sizes = np.array([len(p) for p in polygons], dtype=np.int32)
    loops = (np.concatenate([np.asarray(p, dtype=np.int32) for p in polygons])
             if len(polygons) else np.zeros(0, dtype=np.int32))
    build_loop_mesh(mesh, positions, loops, sizes, flat)


def build_loop_mesh(mesh, positions, loops, sizes, flat=True):
    """Replace the geometry of `mesh` by vertices `positions` (#N by 3) and polygons given as
    flat loop vertex ids `loops` (#L) with `sizes` (#P, summing to #L). Loop order is kept."""
    mesh.clear_geometry()
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    loops = np.asarray(loops, dtype=np.int32).ravel()
    sizes = np.asarray(sizes, dtype=np.int32).ravel()
    starts = np.zeros(len(sizes), dtype=np.int32)
    if len(sizes):
        starts[1:] = np.cumsum(sizes)[:-1]
    mesh.vertices.add(len(positions))
    mesh.vertices.foreach_set("co", positions.astype(np.float32).ravel())
    mesh.loops.add(len(loops))
    mesh.loops.foreach_set("vertex_index", loops)
    mesh.polygons.add(len(sizes))
    mesh.polygons.foreach_set("loop_start", starts)
    mesh.update(calc_edges=True)
    mesh.validate(clean_customdata=False)
    if not flat:
        return
    # Polycube faces are planar: flat shading (sharp_face on every face).
    sharp = np.ones(len(sizes), dtype=bool)
    attr = mesh.attributes.get("sharp_face") or mesh.attributes.new("sharp_face", 'BOOLEAN',
                                                                    'FACE')
    attr.data.foreach_set("value", sharp)


def set_positions(mesh, positions):
    mesh.vertices.foreach_set("co", np.asarray(positions, dtype=np.float32).ravel())
    mesh.update()


def set_shape_keys(obj, basis, keys):
    """Replace the shape keys of obj's mesh: "Basis" at `basis` (#V by 3, also the mesh's own
    positions) and one relative key per (name, positions, value) in `keys`."""
    mesh = obj.data
    if mesh.shape_keys is not None:
        obj.shape_key_clear()
    co = np.asarray(basis, dtype=np.float32).ravel()
    mesh.vertices.foreach_set("co", co)
    block = obj.shape_key_add(name="Basis", from_mix=False)
    block.data.foreach_set("co", co)
    for name, positions, value in keys:
        block = obj.shape_key_add(name=name, from_mix=False)
        block.data.foreach_set("co", np.asarray(positions, dtype=np.float32).ravel())
        block.slider_min, block.slider_max = 0.0, 1.0
        block.value = value
    mesh.update()


def set_uv_map(mesh, name, uv):
    """Create or overwrite UV map `name` with per-loop coordinates `uv` (#L by 2); it becomes
    the active one."""
    layer = mesh.uv_layers.get(name) or mesh.uv_layers.new(name=name)
    layer.data.foreach_set("uv", np.asarray(uv, dtype=np.float32).ravel())
    mesh.uv_layers.active = layer
    return layer


def set_seam_flags(mesh, flags, sharp=False):
    """use_seam of every edge; with `sharp` the same edges are also marked sharp."""
    flags = np.asarray(flags, dtype=bool)
    mesh.edges.foreach_set("use_seam", flags)
    if sharp:
        attr = mesh.attributes.get("sharp_edge")
        if attr is not None and (attr.domain != 'EDGE' or attr.data_type != 'BOOLEAN'):
            mesh.attributes.remove(attr)
            attr = None
        if attr is None:
            attr = mesh.attributes.new("sharp_edge", 'BOOLEAN', 'EDGE')
        attr.data.foreach_set("value", flags)
    mesh.update()


def _attribute(mesh, name, domain, data_type):
    """Attribute `name` of `mesh` on `domain` of `data_type`, made anew if it differs."""
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.domain != domain or attr.data_type != data_type):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(name, data_type, domain)
    return attr


def set_int_attribute(mesh, name, domain, values):
    _attribute(mesh, name, domain, 'INT').data.foreach_set(
        "value", np.asarray(values, dtype=np.int32))


def set_float_attribute(mesh, name, domain, values):
    _attribute(mesh, name, domain, 'FLOAT').data.foreach_set(
        "value", np.asarray(values, dtype=np.float32))


def set_face_color_attribute(mesh, name, colors):
    _attribute(mesh, name, 'FACE', 'FLOAT_COLOR').data.foreach_set(
        "color", np.asarray(colors, dtype=np.float32).ravel())


def set_material_indices(mesh, indices):
    mesh.polygons.foreach_set("material_index", np.asarray(indices, dtype=np.int32))
    mesh.update()


def _select_exactly(bm, vsel, esel, fsel):
    # Deselecting an edge or face also deselects its vertices: clear everything first, then
    # select vertices, edges, faces (in that order).
    for seq in (bm.faces, bm.edges, bm.verts):
        for elem in seq:
            elem.select = False
    for seq, flags in ((bm.verts, vsel), (bm.edges, esel), (bm.faces, fsel)):
        seq.ensure_lookup_table()
        for i in np.flatnonzero(flags).tolist():
            seq[i].select = True


def set_selection(obj, vertices=(), edges=(), faces=()):
    """Select exactly these elements (Blender indices), deselect the rest. Works in Object and
    Edit Mode (through bmesh in Edit Mode)."""
    mesh = obj.data
    vsel = np.zeros(len(mesh.vertices), dtype=bool)
    esel = np.zeros(len(mesh.edges), dtype=bool)
    fsel = np.zeros(len(mesh.polygons), dtype=bool)
    vsel[np.asarray(vertices, dtype=np.int64)] = True
    esel[np.asarray(edges, dtype=np.int64)] = True
    fsel[np.asarray(faces, dtype=np.int64)] = True
    if obj.mode == 'EDIT':
        bm = bmesh.from_edit_mesh(mesh)
        _select_exactly(bm, vsel, esel, fsel)
        bmesh.update_edit_mesh(mesh, loop_triangles=False, destructive=False)
    else:
        # Writing MeshEdge.select (or the .select_edge attribute) crashes bpy 5.0.1 as a
        # module; a bmesh round trip keeps element order and attributes.
        bm = bmesh.new()
        bm.from_mesh(mesh)
        _select_exactly(bm, vsel, esel, fsel)
        bm.to_mesh(mesh)
        bm.free()
        mesh.update()


def set_seams(obj, edge_ids, value):
    """Set use_seam of the given edges (None: all edges). Object and Edit Mode."""
    mesh = obj.data
    if obj.mode == 'EDIT':
        bm = bmesh.from_edit_mesh(mesh)
        bm.edges.ensure_lookup_table()
        ids = range(len(bm.edges)) if edge_ids is None else edge_ids
        for i in ids:
            bm.edges[int(i)].seam = value
        bmesh.update_edit_mesh(mesh, loop_triangles=False, destructive=False)
    else:
        seam = np.zeros(len(mesh.edges), dtype=bool)
        mesh.edges.foreach_get("use_seam", seam)
        if edge_ids is None:
            seam[:] = value
        else:
            seam[np.asarray(edge_ids, dtype=np.int64)] = value
        mesh.edges.foreach_set("use_seam", seam)
        mesh.update()


def selected_edge_ids(obj):
    """Edges selected in the mesh (Edit Mode is synced first)."""
    sync_from_edit_mode(obj)
    return selected(obj.data.edges)


def selected_face_ids(obj):
    sync_from_edit_mode(obj)
    return selected(obj.data.polygons)
