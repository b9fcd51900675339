# Writers: the objects, materials and attributes the add-on makes from results of the core.
# Every function takes the objects and arrays it works on; nothing reads the global context.

import traceback

import bpy
import numpy as np
from mathutils import Matrix

from . import hex_io, mesh_io, state

AXIS_NAMES = "XYZ"
AXIS_COLORS = ((0.80, 0.14, 0.12, 1.0), (0.18, 0.62, 0.20, 1.0), (0.15, 0.32, 0.85, 1.0))
INVALID_COLOR = (1.0, 0.80, 0.05, 1.0)
INVALID_MATERIAL = 3
JACOBIAN_MATERIAL = "Polycube scaled Jacobian"


def _material(name, color, use_attribute):
    mat = bpy.data.materials.get(name)
    if mat is None:
        mat = bpy.data.materials.new(name)
        mat.diffuse_color = color
        if mat.node_tree is None:   # Blender < 5 creates materials without nodes
            mat.use_nodes = True
        nt = mat.node_tree
        bsdf = next((n for n in nt.nodes if n.type == 'BSDF_PRINCIPLED'), None)
        if bsdf is not None:
            bsdf.inputs["Base Color"].default_value = color
            bsdf.inputs["Roughness"].default_value = 0.6
            if use_attribute:
                attr = nt.nodes.new("ShaderNodeAttribute")
                attr.attribute_type = 'GEOMETRY'
                attr.attribute_name = "axis_color"
                attr.location = (bsdf.location.x - 250, bsdf.location.y)
                nt.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def polycube_materials():
    mats = [_material("Polycube %s" % AXIS_NAMES[i], AXIS_COLORS[i], True) for i in range(3)]
    mats.append(_material("Polycube invalid", INVALID_COLOR, False))
    return mats


def _colour_by_axis(mesh, solution, face_patch):
    """A new mesh's faces coloured by the axis of their patch (attribute and materials)."""
    patch_axis = np.asarray(solution.patch_axis, dtype=np.int64)
    axis = patch_axis[face_patch] if len(face_patch) else face_patch
    mesh_io.set_face_color_attribute(mesh, "axis_color",
                                     np.asarray(AXIS_COLORS, dtype=np.float32)[axis])
    for m in polycube_materials():
        mesh.materials.append(m)
    mesh_io.set_material_indices(mesh, axis)


# ---------------------------------------------------------------------------------------------
# Where the outputs go: the collection "Polycube", beside the source or on it (source hidden)

# The slot of each output along x: the source at 0, then the polycube, its mesh, quads and hexes.
SLOTS = {"polycube": 1, "mesh": 2, "quads": 3, "hex": 4}
# Gap between neighbouring slots, as a fraction of the source's largest extent.
MARGIN = 0.25
_COLLECTION_MARK = "polycube_outputs"   # custom property of the add-on's collection


def outputs_collection(src):
    """The add-on's collection "Polycube" (a user's collection of that name is left alone),
    linked into every scene that shows `src`."""
    coll = next((c for c in bpy.data.collections if c.get(_COLLECTION_MARK)), None)
    if coll is None:
        coll = bpy.data.collections.new("Polycube")
        coll[_COLLECTION_MARK] = True
    for scene in src.users_scene:
        if coll not in scene.collection.children_recursive:
            scene.collection.children.link(coll)
    return coll


def _slot_step(src):
    """World distance from one slot to the next along x: the source's extent along x (its
    bounding box in world space) plus the margin."""
    V = mesh_io.read_positions(src.data)
    if len(V) == 0:
        return 1.0
    lo, hi = V.min(0), V.max(0)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    M = np.array(src.matrix_world, dtype=np.float64)
    world = corners @ M[:3, :3].T
    extent = world.max(0) - world.min(0)
    return float(extent[0] + MARGIN * extent.max()) or 1.0


def _set_hidden(obj, hidden):
    for scene in obj.users_scene:
        for layer in scene.view_layers:
            if obj.name in layer.objects:
                obj.hide_set(hidden, view_layer=layer)


def _output_objects(settings):
    return [o for o in (settings.polycube_object, settings.mesh.object, settings.quads.object,
                        settings.hex.object) if o is not None]


def place_output(src, obj, slot, local=None):
    """Put the output `obj` of `src` in the add-on's collection (when it is in no collection,
    e.g. new) and at its place: beside the source, `slot` steps along world x (the default), or
    on it with the source and its other outputs hidden (Object.polycube.placement). `local` is
    the 4x4 from the output's coordinates to the source's (identity by default). The source
    itself is never moved."""
    if not obj.users_collection:
        outputs_collection(src).objects.link(obj)
    settings = src.polycube
    beside = settings.placement == 'BESIDE'
    shift = Matrix.Translation((slot * _slot_step(src) if beside else 0.0, 0.0, 0.0))
    obj.matrix_world = shift @ src.matrix_world @ (local if local is not None else Matrix())
    obj.polycube.source_object = src
    if not beside:
        _set_hidden(src, True)
        for other in _output_objects(settings):
            if other != obj:
                _set_hidden(other, True)
    _set_hidden(obj, False)


def frame_matrix(solution):
    """The solution's frame (local polycube -> source coordinates) as a Blender matrix."""
    return Matrix(np.asarray(solution.frame_matrix, dtype=np.float64).tolist())


def write_polycube_object(src, entry):
    """Create or update `<source>_polycube` from the solution (topology and positions)."""
    sol = entry["solution"]
    settings = src.polycube
    obj = output_object(settings.polycube_object)
    if obj is None:
        name = "%s_polycube" % src.name
        obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
    mesh = obj.data
    mesh_io.build_polygon_mesh(mesh, sol.node_positions, list(sol.polygons))
    arc_of_edge = np.full(len(mesh.edges), -1, dtype=np.int32)
    arc_nodes = np.asarray(sol.arc_nodes, dtype=np.int64).reshape(-1, 2)
    ids = mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(mesh), arc_nodes)
    hit = ids >= 0
    arc_of_edge[ids[hit]] = np.flatnonzero(hit)
    mesh_io.set_int_attribute(mesh, "arc", 'EDGE', arc_of_edge)
    mesh_io.set_int_attribute(mesh, "patch", 'FACE', entry["polygon_patch"])
    mesh_io.set_int_attribute(mesh, "node_vertex", 'POINT', np.asarray(sol.node_vertices))
    colors = np.asarray(AXIS_COLORS, dtype=np.float32)[entry["polygon_axis"]]
    mesh_io.set_face_color_attribute(mesh, "axis_color", colors)
    if len(mesh.materials) != 4:
        mesh.materials.clear()
        for m in polycube_materials():
            mesh.materials.append(m)
    mesh_io.set_material_indices(mesh, entry["polygon_axis"])
    settings.polycube_object = obj
    place_output(src, obj, SLOTS["polycube"], frame_matrix(sol))
    return obj


def apply_coefficients(src):
    """Move the polycube object to the current slider values (evaluate + foreach_set, no
    re-solve) and update the validity flags and the colours of offending faces."""
    settings = src.polycube
    obj = settings.polycube_object
    if obj is None or obj.type != 'MESH':
        settings.slider_message = "No polycube object: click Generate Polycube"
        return False
    entry, msg = state.get_solution(src)
    if entry is None:
        settings.slider_message = msg
        return False
    sol = entry["solution"]
    c = state.coefficient_values(settings)
    if len(c) != entry["dimension"]:
        settings.slider_message = "Sliders do not match the polycube: click Generate Polycube"
        return False
    if obj.mode == 'EDIT':
        settings.slider_message = "Leave Edit Mode of '%s' to see the sliders" % obj.name
        return False
    mesh = obj.data
    positions = sol.evaluate(c)
    if len(mesh.vertices) != len(positions) or len(mesh.polygons) != len(entry["polygon_axis"]):
        settings.slider_message = ("'%s' was edited: click Generate Polycube to rebuild it"
                                   % obj.name)
        return False
    mesh_io.set_positions(mesh, positions)
    report = sol.check(c, min_length=entry["min_length"])
    ok = bool(report["valid"])
    bad = set(int(p) for p in report.get("bad_faces", ()))
    for i, j in report.get("touching_faces", ()):
        bad.update((int(i), int(j)))
    for err in report.get("errors", ()):
        bad.update(int(p) for p in err.get("patches", ()))
    mat = entry["polygon_axis"].copy()
    if bad:
        mat[np.isin(entry["polygon_patch"], np.fromiter(bad, dtype=np.int64))] = INVALID_MATERIAL
    mesh_io.set_material_indices(mesh, mat)
    settings.slider_valid = ok
    settings.valid = ok
    if ok:
        settings.slider_message = ""
    else:
        parts = []
        if len(report.get("zero_arcs", ())):
            parts.append("%d zero-length arc(s)" % len(report["zero_arcs"]))
        if len(report.get("touching_faces", ())):
            parts.append("%d touching face pair(s)" % len(report["touching_faces"]))
        if len(report.get("bad_faces", ())):
            parts.append("%d crossing face(s)" % len(report["bad_faces"]))
        settings.slider_message = ("Outside the valid region: %s. Click Make Valid"
                                   % (", ".join(parts) or "invalid polycube"))
    return True


def on_coefficient_changed(src):
    """Update callback of a slider (src is the coefficient's owner object)."""
    if state.updates_suspended() or src is None:
        return
    state.mark_outputs_stale(src.polycube)
    try:
        apply_coefficients(src)
    except Exception as exc:  # noqa: BLE001  (an update callback must never raise)
        traceback.print_exc()
        src.polycube.slider_message = "Internal error: %s: %s" % (type(exc).__name__, exc)


def write_polycube_mesh(src, solution, param, data):
    """Create or replace `<source>_polycube_mesh` from a Parameterization of `solution`: the
    source's polygons (or the split triangles), Basis = the source shape in the polycube's local
    frame, shape key "Polycube" = the map, UV map "Polycube", patch attribute and axis
    materials."""
    settings = src.polycube
    V = np.asarray(state.field(param, "V"), dtype=np.float64).reshape(-1, 3)
    Fp = np.asarray(state.field(param, "F"), dtype=np.int64).reshape(-1, 3)
    V_mesh = np.asarray(state.field(param, "V_mesh"), dtype=np.float64).reshape(-1, 3)
    uv = np.asarray(state.field(param, "uv"), dtype=np.float64).reshape(-1, 2)
    face_patch = np.asarray(state.field(param, "face_patch"), dtype=np.int64).ravel()
    basis = solution.to_local(V_mesh)
    same_topology = (len(V) == len(data["V"]) and Fp.shape == data["F"].shape
                     and np.array_equal(Fp, data["F"]))
    name = "%s_polycube_mesh" % src.name
    obj = output_object(settings.mesh.object)
    mesh = bpy.data.meshes.new(name)
    if same_topology:
        loops, sizes = mesh_io.read_polygons(src.data)
        mesh_io.build_loop_mesh(mesh, basis, loops, sizes, flat=False)
        loop_uv = np.zeros((len(loops), 2), dtype=np.float64)
        loop_uv[data["tri_loops"].ravel()] = uv
        polygon_patch = np.zeros(len(sizes), dtype=np.int64)
        polygon_patch[data["tri_polygon"]] = face_patch
    else:
        mesh_io.build_loop_mesh(mesh, basis, Fp.ravel(), np.full(len(Fp), 3), flat=False)
        loop_uv = uv
        polygon_patch = face_patch
    # Graph edges stay seams, and sharp: they are the polycube's edges (a split only halves
    # edges inside a patch).
    ids = mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(mesh), data["seams"])
    flags = np.zeros(len(mesh.edges), dtype=bool)
    flags[ids[ids >= 0]] = True
    mesh_io.set_seam_flags(mesh, flags, sharp=True)
    mesh_io.set_uv_map(mesh, "Polycube", loop_uv)
    mesh_io.set_int_attribute(mesh, "patch", 'FACE', polygon_patch)
    _colour_by_axis(mesh, solution, polygon_patch)
    old = None
    if obj is None:
        obj = bpy.data.objects.new(name, mesh)
    else:
        old = obj.data
        if old.shape_keys is not None:
            obj.shape_key_clear()
        obj.data = mesh
    if old is not None and old.users == 0:
        bpy.data.meshes.remove(old)
    # Shown on the polycube; the key's value morphs back to the source shape.
    mesh_io.set_shape_keys(obj, basis, [("Polycube", V, 1.0)])
    settings.mesh.object = obj
    place_output(src, obj, SLOTS["mesh"], frame_matrix(solution))
    return obj


def output_object(current):
    """The object to (re)use for an output: `current` (the pointer on the source) when it is a
    mesh object, else None (create one). Never an object found by its name: a user's object
    that happens to be called `<source>_quads` is theirs."""
    return current if current is not None and current.type == 'MESH' else None


def replace_mesh(obj, name, mesh):
    """Give `mesh` to `obj` (created when None); the old mesh is removed when nothing else uses
    it. The caller places it (place_output)."""
    old = None
    if obj is None:
        obj = bpy.data.objects.new(name, mesh)
        obj.show_wire = True      # a mesh of cells: show its edges
    else:
        old = obj.data
        obj.data = mesh
    if old is not None and old.users == 0:
        bpy.data.meshes.remove(old)
        mesh.name = name
    return obj


def write_quad_object(src, res):
    """Create or replace `<source>_quads` from a quad_mesh result: the quads in the source's
    local space, a patch and an axis colour per face, per face the FLOAT attributes
    `scaled_jacobian` (Verdict's) and `surface_jacobian` (against the source; <= 0: folded), the
    polycube corners as a point attribute `corner` (node index, -1 elsewhere)."""
    settings = src.polycube
    name = "%s_quads" % src.name
    V = np.asarray(res["V"], dtype=np.float64).reshape(-1, 3)
    Q = np.asarray(res["Q"], dtype=np.int32).reshape(-1, 4)
    face_patch = np.asarray(res["face_patch"], dtype=np.int64).ravel()
    mesh = bpy.data.meshes.new(name)
    mesh_io.build_loop_mesh(mesh, V, Q.ravel(), np.full(len(Q), 4, dtype=np.int32), flat=False)
    mesh_io.set_int_attribute(mesh, "patch", 'FACE', face_patch)
    for figure in ("scaled_jacobian", "surface_jacobian"):
        mesh_io.set_float_attribute(mesh, figure, 'FACE', res[figure])
    corner = np.full(len(V), -1, dtype=np.int32)
    nv = np.asarray(res["node_vertex"], dtype=np.int64).ravel()
    corner[nv[(nv >= 0) & (nv < len(V))]] = np.flatnonzero((nv >= 0) & (nv < len(V)))
    mesh_io.set_int_attribute(mesh, "corner", 'POINT', corner)
    _colour_by_axis(mesh, res["solution"], face_patch)
    obj = replace_mesh(output_object(settings.quads.object), name, mesh)
    settings.quads.object = obj
    place_output(src, obj, SLOTS["quads"])
    return obj


def jacobian_material():
    """A material colouring the faces by their `scaled_jacobian` attribute through a colour
    ramp: red at 0 (and below: inverted), yellow at 0.5, green at 1."""
    mat = bpy.data.materials.get(JACOBIAN_MATERIAL)
    if mat is not None:
        return mat
    mat = bpy.data.materials.new(JACOBIAN_MATERIAL)
    mat.diffuse_color = (0.2, 0.7, 0.2, 1.0)
    if mat.node_tree is None:   # Blender < 5 creates materials without nodes
        mat.use_nodes = True
    nt = mat.node_tree
    bsdf = next((n for n in nt.nodes if n.type == 'BSDF_PRINCIPLED'), None)
    if bsdf is None:
        return mat
    bsdf.inputs["Roughness"].default_value = 0.6
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = 'GEOMETRY'
    attr.attribute_name = "scaled_jacobian"
    attr.location = (bsdf.location.x - 520, bsdf.location.y)
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.location = (bsdf.location.x - 300, bsdf.location.y)
    elements = ramp.color_ramp.elements
    elements[0].position, elements[0].color = 0.0, (0.85, 0.05, 0.05, 1.0)
    elements[1].position, elements[1].color = 1.0, (0.05, 0.75, 0.10, 1.0)
    elements.new(0.5).color = (0.95, 0.80, 0.05, 1.0)
    nt.links.new(attr.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def write_hex_object(src, res):
    """Create or replace `<source>_hex` from a hex_mesh result: every hex face once (faces
    shared by two hexes merged, boundary faces outward) in the source's local space, with per
    face the FLOAT attributes `scaled_jacobian` (the minimum over its hexes) and
    `surface_jacobian` (a boundary face's against the source, <= 0: folded over it; NaN inside)
    and the INT attribute `hex_count` (1 on the boundary, 2 inside), coloured by the Jacobian
    material."""
    settings = src.polycube
    name = "%s_hex" % src.name
    V = np.asarray(res["V"], dtype=np.float64).reshape(-1, 3)
    H = np.asarray(res["H"], dtype=np.int64).reshape(-1, 8)
    Q, hexes = hex_io.hex_faces(H)
    per_hex = np.asarray(res["scaled_jacobian"], dtype=np.float64)
    mesh = bpy.data.meshes.new(name)
    mesh_io.build_loop_mesh(mesh, V, Q.ravel(), np.full(len(Q), 4, dtype=np.int32))
    mesh_io.set_float_attribute(mesh, "scaled_jacobian", 'FACE',
                                hex_io.face_minimum(per_hex, hexes))
    mesh_io.set_float_attribute(mesh, "surface_jacobian", 'FACE', hex_io.on_faces(
        Q, res["boundary"], res["boundary_surface_jacobian"]))
    mesh_io.set_int_attribute(mesh, "hex_count", 'FACE', 1 + (hexes[:, 1] >= 0))
    mesh.materials.append(jacobian_material())
    obj = replace_mesh(output_object(settings.hex.object), name, mesh)
    settings.hex.object = obj
    place_output(src, obj, SLOTS["hex"])
    return obj


def mesh_object(collection, name, V, F, seams):
    """A new mesh object in `collection` of triangles F over V with the vertex pairs `seams`
    marked as seams."""
    mesh = bpy.data.meshes.new(name)
    F = np.asarray(F, dtype=np.int32).reshape(-1, 3)
    mesh_io.build_loop_mesh(mesh, V, F.ravel(), np.full(len(F), 3, dtype=np.int32), flat=False)
    ids = mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(mesh), seams)
    flags = np.zeros(len(mesh.edges), dtype=bool)
    flags[ids[ids >= 0]] = True
    mesh_io.set_seam_flags(mesh, flags)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def triangulated_copy(src, data):
    """A new object `<source>_triangulated`: the source's loop triangles (data of
    mesh_io.read_source) with its seams, in the source's collections and place. It takes the
    source's place: the source is hidden (not changed), so that the two do not z-fight."""
    obj = mesh_object(src.users_collection[0], "%s_triangulated" % src.name, data["V"],
                      data["F"], data["seams"])
    for coll in src.users_collection[1:]:
        coll.objects.link(obj)
    obj.matrix_world = src.matrix_world.copy()
    obj.polycube.placement = src.polycube.placement
    _set_hidden(src, True)
    return obj
