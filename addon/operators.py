# Operators under bpy.ops.polycube.*: thin wrappers that read the mesh (mesh_io), call the
# native core, store results on Object.polycube and write the polycube object back.
#
# Every operator works from Object and Edit Mode, reports with self.report, returns
# {'CANCELLED'} on failure and is one undo step. Helpers take the objects they work on as
# arguments; nothing here reads the global bpy.context.

import hashlib
import json
import time
import traceback

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty
from mathutils import Matrix

from . import hex_io, mesh_io, native

AXIS_NAMES = "XYZ"
AXIS_COLORS = ((0.80, 0.14, 0.12, 1.0), (0.18, 0.62, 0.20, 1.0), (0.15, 0.32, 0.85, 1.0))
INVALID_COLOR = (1.0, 0.80, 0.05, 1.0)
INVALID_MATERIAL = 3
NO_GRAPH = "No graph edges: mark the layout graph as seams first"
MAX_QUADS = 2_000_000   # Quad Mesh refuses sizes that would make more
MAX_HEXES = 1_000_000   # and Hex Mesh
JACOBIAN_MATERIAL = "Polycube scaled Jacobian"

# Solutions of the core, keyed by the solve key stored on the source (not saved in the .blend;
# rebuilt by re-solving with the stored inputs when first needed).
_CACHE = {}
_CACHE_SIZE = 16
_suspend_updates = 0


# ---------------------------------------------------------------------------------------------
# Source / polycube object resolution and checks

def source_of(obj):
    """The mesh a polycube object came from, or the object itself."""
    if obj is not None and obj.type == 'MESH':
        src = obj.polycube.source_object
        if src is not None and src.type == 'MESH':
            return src
    return obj


def object_problem(obj):
    """A message when `obj` cannot be used as a source mesh, else None."""
    if obj is None:
        return "No active object: select a mesh object with a seam graph"
    if obj.type != 'MESH':
        return "'%s' is not a mesh (it is of type %s): select a mesh object" % (
            obj.name, obj.type)
    return None


def native_problem():
    if native.module() is None and native.load() is None:
        return native.error() or "native module 'polycube' is not loaded"
    return None


def read_source_checked(obj):
    """(data, warnings, error). Syncs Edit Mode, refuses empty meshes, warns on modifiers."""
    warnings = []
    data = mesh_io.read_source(obj)
    if len(data["V"]) == 0 or len(data["F"]) == 0:
        return None, warnings, "Mesh '%s' is empty: it has no vertices or faces" % obj.name
    if len(obj.modifiers):
        warnings.append("'%s' has %d modifier(s): using the base mesh, modifiers are ignored"
                        % (obj.name, len(obj.modifiers)))
    return data, warnings, None


def _error_elements(err, data):
    """Map an error dict of the core onto Blender element indices of the source mesh."""
    verts = sorted(set(int(v) for v in err.get("vertices", ()) if 0 <= int(v) < len(data["V"])))
    pairs = np.asarray(list(err.get("edges", ())), dtype=np.int64).reshape(-1, 2)
    eids = mesh_io.edge_ids_of_pairs(data["edges"], pairs)
    edges = sorted(set(int(e) for e in eids if e >= 0))
    tris = np.asarray(list(err.get("faces", ())), dtype=np.int64)
    tris = tris[(tris >= 0) & (tris < len(data["tri_polygon"]))]
    faces = sorted(set(int(f) for f in data["tri_polygon"][tris]))
    return {"vertices": verts, "edges": edges, "faces": faces,
            "patches": [int(p) for p in err.get("patches", ())],
            "arcs": [int(a) for a in err.get("arcs", ())]}


def store_problems(settings, errors, omitted, data):
    settings.problems.clear()
    for err in errors:
        item = settings.problems.add()
        item.code = str(err.get("code", ""))
        item.message = str(err.get("message", ""))
        item.elements = json.dumps(_error_elements(err, data) if data is not None else {})
    settings.problems_omitted = int(omitted)
    settings.active_problem = 0


def store_stats(settings, info):
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops", "dimension"):
        setattr(settings, key, int(info.get(key, 0) if isinstance(info, dict)
                                   else getattr(info, key)))


def load_state(settings):
    if not settings.state_json:
        return None
    try:
        return json.loads(settings.state_json)
    except ValueError:
        return None


def _solve_key(state):
    inputs = {k: state[k] for k in sorted(state) if k != "offsets"}
    return hashlib.sha1(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def _solve_kwargs(state, target_offsets=None, refit=False):
    """Keywords of polycube.solve (and of the meshers, which solve first) for the inputs in
    `state`: energy, constraints, and the frame / permutation fixed unless refit."""
    kwargs = dict(energy=state["energy"], min_length=state["min_length"],
                  lengths=[(int(a), float(l)) for a, l in state["lengths"]],
                  separations=[(int(i), int(j), float(lo)) for i, j, lo in state["separations"]])
    if not refit and state.get("frame"):
        fr = state["frame"]
        kwargs.update(frame={"rotation": np.asarray(fr["rotation"], dtype=np.float64),
                             "scale": float(fr["scale"]),
                             "translation": np.asarray(fr["translation"], dtype=np.float64)},
                      permutation=[int(p) for p in state["permutation"]],
                      fit_rotation=False, try_permutations=False)
    if target_offsets is not None:
        kwargs["target_offsets"] = np.asarray(target_offsets, dtype=np.float64)
    return kwargs


def _solve(data, state, target_offsets=None, refit=False):
    """Call polycube.solve with the inputs in `state` (frame/permutation fixed unless refit)."""
    return native.module().solve(data["V"], data["F"], data["seams"],
                                 **_solve_kwargs(state, target_offsets, refit))


def _entry_of(solution, min_length):
    polygon_patch = np.asarray(solution.polygon_patch, dtype=np.int64)
    patch_axis = np.asarray(solution.patch_axis, dtype=np.int64)
    return {"solution": solution, "polygon_patch": polygon_patch,
            "polygon_axis": patch_axis[polygon_patch] if len(polygon_patch) else polygon_patch,
            "patch_axis": patch_axis, "dimension": int(solution.dimension),
            "min_length": float(min_length)}


def _cache_put(key, entry):
    _CACHE.pop(key, None)
    _CACHE[key] = entry
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))


def get_solution(src):
    """(entry, message): the Solution of the last Generate of `src`, rebuilt by re-solving with
    the stored frame, permutation and constraints when it is not in memory (after reopening
    the file or undo)."""
    settings = src.polycube
    state = load_state(settings)
    if state is None:
        return None, "No polycube yet: click Generate Polycube"
    key = _solve_key(state)
    entry = _CACHE.get(key)
    if entry is not None:
        return entry, ""
    problem = native_problem()
    if problem:
        return None, problem
    data = mesh_io.read_source(src)
    if len(data["V"]) == 0:
        return None, "Mesh '%s' is empty: click Generate Polycube" % src.name
    if mesh_io.fingerprint(data) != state["fingerprint"]:
        return None, ("Mesh '%s' changed since the last Generate: click Generate Polycube"
                      % src.name)
    pc = native.module()
    try:
        sol = _solve(data, state, target_offsets=state.get("target_offsets"))
    except (pc.PolycubeError, ValueError) as exc:
        return None, "Could not rebuild the polycube: %s" % _message_of(exc)
    entry = _entry_of(sol, state["min_length"])
    stored = np.asarray(state.get("offsets", []), dtype=np.float64)
    offsets = np.asarray(sol.offsets, dtype=np.float64)
    entry["rebuild_deviation"] = (float(np.abs(stored - offsets).max())
                                  if stored.shape == offsets.shape and len(stored) else 0.0)
    _cache_put(key, entry)
    return entry, ""


def _message_of(exc):
    return getattr(exc, "message", None) or str(exc)


def coefficient_values(settings):
    c = np.zeros(len(settings.coefficients), dtype=np.float64)
    if len(c):
        settings.coefficients.foreach_get("value", c)
    return c


# ---------------------------------------------------------------------------------------------
# The polycube object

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


def _polycube_materials():
    mats = [_material("Polycube %s" % AXIS_NAMES[i], AXIS_COLORS[i], True) for i in range(3)]
    mats.append(_material("Polycube invalid", INVALID_COLOR, False))
    return mats


def polycube_matrix(src, frame):
    R = Matrix([list(map(float, row)) for row in frame["rotation"]]).to_4x4()
    T = Matrix.Translation([float(x) for x in frame["translation"]])
    S = Matrix.Scale(float(frame["scale"]), 4)
    return src.matrix_world @ T @ R @ S


def write_polycube_object(src, entry, frame):
    """Create or update `<source>_polycube` from the solution (topology and positions)."""
    sol = entry["solution"]
    settings = src.polycube
    obj = settings.polycube_object
    if obj is None or obj.type != 'MESH':
        name = "%s_polycube" % src.name
        obj = bpy.data.objects.get(name)
        if obj is None or obj.type != 'MESH':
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
        for m in _polycube_materials():
            mesh.materials.append(m)
    mesh_io.set_material_indices(mesh, entry["polygon_axis"])
    for coll in src.users_collection:
        if obj.name not in coll.objects:
            coll.objects.link(obj)
    obj.matrix_world = polycube_matrix(src, frame)
    obj.polycube.source_object = src
    settings.polycube_object = obj
    return obj


def apply_coefficients(src):
    """Move the polycube object to the current slider values (evaluate + foreach_set, no
    re-solve) and update the validity flags and the colours of offending faces."""
    settings = src.polycube
    obj = settings.polycube_object
    if obj is None or obj.type != 'MESH':
        settings.slider_message = "No polycube object: click Generate Polycube"
        return False
    entry, msg = get_solution(src)
    if entry is None:
        settings.slider_message = msg
        return False
    sol = entry["solution"]
    c = coefficient_values(settings)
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


def mark_outputs_stale(settings):
    """The polycube changed: the meshes made from it are out of date."""
    if settings.mesh_object is not None:
        settings.mesh_stale = True
    if settings.quad_object is not None:
        settings.quad_stale = True
    if settings.hex_object is not None:
        settings.hex_stale = True


def on_coefficient_changed(src):
    """Update callback of a slider (src is the coefficient's owner object)."""
    if _suspend_updates or src is None:
        return
    mark_outputs_stale(src.polycube)
    try:
        apply_coefficients(src)
    except Exception as exc:  # noqa: BLE001  (an update callback must never raise)
        traceback.print_exc()
        src.polycube.slider_message = "Internal error: %s: %s" % (type(exc).__name__, exc)


def reset_coefficients(settings):
    global _suspend_updates
    _suspend_updates += 1
    try:
        for item in settings.coefficients:
            item.value = 0.0
    finally:
        _suspend_updates -= 1


def _store_solution(src, entry, state, data):
    """Results, sliders and rebuild state of a fresh solution on src.polycube."""
    global _suspend_updates
    sol = entry["solution"]
    settings = src.polycube
    state["offsets"] = [float(x) for x in np.asarray(sol.offsets)]
    state["frame"] = {"rotation": np.asarray(sol.rotation, dtype=float).tolist(),
                      "scale": float(sol.scale),
                      "translation": np.asarray(sol.translation, dtype=float).tolist()}
    state["permutation"] = [int(p) for p in np.asarray(sol.permutation)]
    state["fingerprint"] = mesh_io.fingerprint(data)
    settings.state_json = json.dumps(state)
    settings.fingerprint = state["fingerprint"]
    _cache_put(_solve_key(state), entry)
    store_stats(settings, sol)
    settings.energy = float(sol.energy)
    settings.valid = bool(sol.valid)
    settings.graph_ok = True
    settings.validated = True
    settings.problems.clear()
    settings.problems_omitted = 0
    free = np.asarray(sol.free_patches, dtype=np.int64)
    _suspend_updates += 1
    try:
        settings.coefficients.clear()
        for p in free:
            item = settings.coefficients.add()
            item.patch = int(p)
            item.axis = int(entry["patch_axis"][p])
            item.value = 0.0
    finally:
        _suspend_updates -= 1
    settings.active_coefficient = 0
    mark_outputs_stale(settings)
    write_polycube_object(src, entry, state["frame"])
    apply_coefficients(src)


# ---------------------------------------------------------------------------------------------
# Operators

class _PolycubeOperator:
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        # Expected failures are reported by run(); anything else is a bug, but it must not
        # surface as a traceback in the user's face.
        try:
            return self.run(context)
        except Exception as exc:  # noqa: BLE001
            traceback.print_exc()
            return self.fail("Internal error in %s: %s: %s (details in the console)" % (
                self.bl_idname, type(exc).__name__, exc))

    def fail(self, message, settings=None):
        if settings is not None:
            settings.status = message
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def done(self, settings, message):
        """Success: the message on the panel's status line and in the report."""
        settings.status = message
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def source(self, context):
        """(source object, error message)."""
        obj = source_of(context.active_object)
        return obj, object_problem(obj)

    def source_data(self, context):
        """(source, data, warnings, failed): the prologue of the operators that read the
        source mesh: resolve the source, check the native module, read the mesh (Edit Mode
        synced). `failed` is None, or the {'CANCELLED'} set after reporting why."""
        obj, problem = self.source(context)
        if problem:
            return obj, None, [], self.fail(problem)
        problem = native_problem()
        if problem:
            return obj, None, [], self.fail(problem, obj.polycube)
        data, warnings, problem = read_source_checked(obj)
        if problem:
            return obj, None, warnings, self.fail(problem, obj.polycube)
        return obj, data, warnings, None

    def mesher_data(self, context, output, verb):
        """(source, data, solve keywords, warnings, failed): the prologue of the meshers, after
        source_data(): a graph is marked, the output object `output` (a pointer name on
        Object.polycube) is not in Edit Mode, and mesher_inputs() accepts the polycube."""
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return obj, data, None, warnings, failed
        settings = obj.polycube
        if len(data["seams"]) == 0:
            return obj, data, None, warnings, self.fail(NO_GRAPH, settings)
        out = getattr(settings, output)
        if out is not None and out.mode == 'EDIT':
            return obj, data, None, warnings, self.fail(
                "Leave Edit Mode of '%s' before %s" % (out.name, verb), settings)
        kwargs, msg = mesher_inputs(obj, data)
        if kwargs is None:
            return obj, data, None, warnings, self.fail(msg, settings)
        return obj, data, kwargs, warnings, None


class POLYCUBE_OT_mark_graph(_PolycubeOperator, bpy.types.Operator):
    """Mark the selected edges as graph edges (seams)"""
    bl_idname = "polycube.mark_graph"
    bl_label = "Mark as Graph Edges"

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        ids = mesh_io.selected_edge_ids(obj)
        if len(ids) == 0:
            return self.fail("No edges selected: select the graph edges in Edit Mode",
                             obj.polycube)
        mesh_io.set_seams(obj, ids, True)
        return self.done(obj.polycube, "Marked %d edge(s) as graph edges" % len(ids))


class POLYCUBE_OT_clear_graph(_PolycubeOperator, bpy.types.Operator):
    """Clear all graph edges (seams) of the mesh"""
    bl_idname = "polycube.clear_graph"
    bl_label = "Clear Graph"

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        mesh_io.set_seams(obj, None, False)
        settings = obj.polycube
        settings.validated = False
        settings.graph_ok = False
        settings.problems.clear()
        return self.done(settings, "Graph cleared")


class POLYCUBE_OT_validate(_PolycubeOperator, bpy.types.Operator):
    """Check the seam graph: counts of nodes, arcs, patches, genus, inner loops and the
    dimension of the shape space, or every problem found"""
    bl_idname = "polycube.validate"
    bl_label = "Validate"

    def run(self, context):
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return failed
        for w in warnings:
            self.report({'WARNING'}, w)
        return validate_source(self, obj, data, warnings)


def validate_source(op, obj, data, warnings, prefix=""):
    """Validate the seams in `data` (read from obj) for operator `op`: statistics or problems
    on obj.polycube, the status line starting with `prefix`."""
    settings = obj.polycube
    if len(data["seams"]) == 0:
        settings.validated, settings.graph_ok = True, False
        store_problems(settings, [], 0, data)
        return op.fail(prefix + NO_GRAPH, settings)
    pc = native.module()
    try:
        res = pc.validate(data["V"], data["F"], data["seams"])
    except ValueError as exc:
        return op.fail(prefix + "Cannot validate: %s" % exc, settings)
    settings.validated = True
    settings.graph_ok = bool(res["ok"])
    store_problems(settings, res.get("errors", []), res.get("omitted", 0), data)
    notes = list(warnings)
    state = load_state(settings)
    if state is not None and state.get("fingerprint") != mesh_io.fingerprint(data):
        notes.append("mesh changed since the last Generate: Generate again")
        op.report({'WARNING'}, "Mesh '%s' changed since the last Generate" % obj.name)
    if not res["ok"]:
        n = len(settings.problems) + settings.problems_omitted
        return op.fail(prefix + "Invalid graph: %d problem(s), first: %s" % (
            n, settings.problems[0].message if len(settings.problems) else "?"), settings)
    store_stats(settings, res)
    settings.status = prefix + (
        "Valid graph: %d nodes, %d arcs, %d patches, genus %d, %d inner loops, dimension %d"
        % (settings.nodes, settings.arcs, settings.patches, settings.genus,
           settings.inner_loops, settings.dimension))
    if notes:
        settings.status += " (" + "; ".join(notes) + ")"
    op.report({'INFO'}, settings.status)
    return {'FINISHED'}


class POLYCUBE_OT_select_problem(_PolycubeOperator, bpy.types.Operator):
    """Select the vertices, edges and faces of this problem in Edit Mode"""
    bl_idname = "polycube.select_problem"
    bl_label = "Select"

    index: IntProperty(name="Problem", default=0)

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        settings = obj.polycube
        if not 0 <= self.index < len(settings.problems):
            return self.fail("No problem #%d: validate again" % self.index, settings)
        try:
            el = json.loads(settings.problems[self.index].elements)
        except ValueError:
            el = {}
        mesh = obj.data
        verts = [v for v in el.get("vertices", ()) if v < len(mesh.vertices)]
        edges = [e for e in el.get("edges", ()) if e < len(mesh.edges)]
        faces = [f for f in el.get("faces", ()) if f < len(mesh.polygons)]
        if not (verts or edges or faces):
            return self.fail("This problem names no mesh elements", settings)
        # Edges and faces bring their vertices (and faces their edges) so that the selection
        # is consistent in every select mode.
        ev = mesh_io.edge_pairs(mesh)
        vset = set(verts)
        eset = set(edges)
        if edges:
            vset.update(ev[edges].ravel().tolist())
        if faces:
            for f in faces:
                poly = mesh.polygons[f]
                vset.update(poly.vertices)
                eset.update(mesh.loops[li].edge_index
                            for li in range(poly.loop_start, poly.loop_start + poly.loop_total))
        if context.view_layer.objects.active is not obj:
            context.view_layer.objects.active = obj
        if obj.mode != 'EDIT':
            bpy.ops.object.mode_set(mode='EDIT')
        context.tool_settings.mesh_select_mode = (not (edges or faces), bool(edges) and not faces,
                                                  bool(faces))
        mesh_io.set_selection(obj, sorted(vset), sorted(eset), faces)
        settings.active_problem = self.index
        msg = "Selected %d vertices, %d edges, %d faces of: %s" % (
            len(vset), len(eset), len(faces), settings.problems[self.index].code)
        self.report({'INFO'}, msg)
        return {'FINISHED'}


def _constraint_inputs(settings):
    lengths, separations = [], []
    for c in settings.constraints:
        if c.kind in {'LENGTH', 'FLIP'}:
            lengths.append([int(c.arc), float(c.length)])
        else:
            separations.append([int(c.patch_a), int(c.patch_b), float(c.lower)])
    return lengths, separations


class POLYCUBE_OT_generate(_PolycubeOperator, bpy.types.Operator):
    """Solve for the polycube of the seam graph and create or update <source>_polycube"""
    bl_idname = "polycube.generate"
    bl_label = "Generate Polycube"

    refit: BoolProperty(name="Refit", description="Fit rotation and axis permutation again "
                        "instead of keeping the frame of the last Generate", default=False)

    def run(self, context):
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return failed
        settings = obj.polycube
        if len(data["seams"]) == 0:
            return self.fail(NO_GRAPH, settings)
        pcobj = settings.polycube_object
        if pcobj is not None and pcobj.mode == 'EDIT':
            if context.view_layer.objects.active is not pcobj:
                return self.fail("Leave Edit Mode of '%s' before generating" % pcobj.name,
                                 settings)
            # The user selected edges / faces of the polycube for constraints: rebuild it in
            # Object Mode and come back.
            bpy.ops.object.mode_set(mode='OBJECT')
            try:
                return self._generate(obj, data, warnings)
            finally:
                bpy.ops.object.mode_set(mode='EDIT')
        return self._generate(obj, data, warnings)

    def _generate(self, obj, data, warnings):
        settings = obj.polycube
        notes = list(warnings)
        old = load_state(settings)
        fp = mesh_io.fingerprint(data)
        refit = self.refit or old is None
        if old is not None and old.get("fingerprint") != fp:
            refit = True
            notes.append("mesh changed since the last Generate: refitted")
            if len(settings.constraints):
                notes.append("%d constraint(s) cleared" % len(settings.constraints))
                settings.constraints.clear()
        lengths, separations = _constraint_inputs(settings)
        state = {"energy": settings.energy_kind, "min_length": float(settings.min_length),
                 "lengths": lengths, "separations": separations, "target_offsets": None,
                 "frame": None if refit else old.get("frame"),
                 "permutation": None if refit else old.get("permutation")}
        pc = native.module()
        t0 = time.perf_counter()
        try:
            sol = _solve(data, state, refit=refit)
        except pc.PolycubeError as exc:
            store_problems(settings, list(getattr(exc, "errors", [])),
                           getattr(exc, "omitted", 0), data)
            settings.graph_ok = exc.code in ("infeasible_constraints", "invalid_argument")
            return self.fail("Cannot generate: %s [%s]" % (_message_of(exc), exc.code),
                             settings)
        except ValueError as exc:
            return self.fail("Cannot generate: %s" % exc, settings)
        ms = (time.perf_counter() - t0) * 1e3
        if sol.reoriented:
            notes.append("the mesh's faces point inward: solved as if reversed (Recalculate "
                         "Outside fixes the mesh itself)")
        entry = _entry_of(sol, state["min_length"])
        _store_solution(obj, entry, state, data)
        settings.status = ("Polycube '%s': %d nodes, %d arcs, %d patches, dimension %d, "
                           "energy %.4g, %s (%.0f ms)" % (
                               settings.polycube_object.name, settings.nodes, settings.arcs,
                               settings.patches, settings.dimension, settings.energy,
                               "valid" if sol.valid else "NOT valid", ms))
        if notes:
            settings.status += " (" + "; ".join(notes) + ")"
        for n in notes:
            self.report({'WARNING'}, n)
        self.report({'INFO'} if sol.valid else {'WARNING'}, settings.status)
        return {'FINISHED'}


class POLYCUBE_OT_reset_sliders(_PolycubeOperator, bpy.types.Operator):
    """Set every slider to 0: the optimal fit"""
    bl_idname = "polycube.reset_sliders"
    bl_label = "Reset"

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        settings = obj.polycube
        reset_coefficients(settings)
        if not apply_coefficients(obj):
            return self.fail(settings.slider_message, settings)
        return self.done(settings, "Sliders reset to the optimal fit")


class POLYCUBE_OT_make_valid(_PolycubeOperator, bpy.types.Operator):
    """Re-solve with the current offsets as targets (same frame and permutation) and reset
    the sliders to the new solution"""
    bl_idname = "polycube.make_valid"
    bl_label = "Make Valid"

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        settings = obj.polycube
        entry, msg = get_solution(obj)
        if entry is None:
            return self.fail(msg, settings)
        data, warnings, problem = read_source_checked(obj)
        if problem:
            return self.fail(problem, settings)
        state = load_state(settings)
        targets = np.asarray(entry["solution"].offsets_for(coefficient_values(settings)),
                             dtype=np.float64)
        pc = native.module()
        try:
            sol = _solve(data, state, target_offsets=targets)
        except pc.PolycubeError as exc:
            return self.fail("Cannot make valid: %s [%s]" % (_message_of(exc), exc.code),
                             settings)
        state["target_offsets"] = [float(x) for x in targets]
        _store_solution(obj, _entry_of(sol, state["min_length"]), state, data)
        settings.status = ("Re-solved from the slider shape: %s" %
                           ("valid" if sol.valid else "still NOT valid"))
        self.report({'INFO'} if sol.valid else {'WARNING'}, settings.status)
        return {'FINISHED'}


def _polycube_and_entry(op, context):
    """(source, polycube object, entry) for the constraint operators, or a failure set."""
    obj, problem = op.source(context)
    if problem:
        return None, None, None, op.fail(problem)
    settings = obj.polycube
    pcobj = settings.polycube_object
    if pcobj is None:
        return None, None, None, op.fail("No polycube object: click Generate Polycube",
                                         settings)
    entry, msg = get_solution(obj)
    if entry is None:
        return None, None, None, op.fail(msg, settings)
    return obj, pcobj, entry, None


def _selected_arcs(pcobj):
    eids = mesh_io.selected_edge_ids(pcobj)
    arcs = mesh_io.read_int_attribute(pcobj, "arc", 'EDGE')
    if arcs is None or len(arcs) != len(pcobj.data.edges):
        return []
    return sorted(set(int(a) for a in arcs[eids] if a >= 0))


def _set_length(settings, arc, kind, factor, length):
    for i in reversed(range(len(settings.constraints))):
        c = settings.constraints[i]
        if c.kind in {'LENGTH', 'FLIP'} and c.arc == arc:
            settings.constraints.remove(i)
    c = settings.constraints.add()
    c.kind, c.arc, c.factor, c.length = kind, arc, factor, length


class POLYCUBE_OT_constraint_length(_PolycubeOperator, bpy.types.Operator):
    """Prescribe the length of the selected polycube edges: k times their current length,
    or flip their direction (Generate applies it)"""
    bl_idname = "polycube.constraint_length"
    bl_label = "Edge Length"

    mode: EnumProperty(name="Mode", items=[("SCALE", "Scale", "k times the current length"),
                                          ("FLIP", "Flip", "Reverse the direction")],
                       default="SCALE")
    factor: FloatProperty(name="k", description="Length factor", default=2.0, min=1e-3,
                          soft_max=10.0)

    def run(self, context):
        obj, pcobj, entry, failed = _polycube_and_entry(self, context)
        if failed:
            return failed
        settings = obj.polycube
        arcs = _selected_arcs(pcobj)
        if not arcs:
            return self.fail("Select an edge of '%s' that is an arc (chords splitting faces "
                             "with holes are not arcs)" % pcobj.name, settings)
        current = np.asarray(entry["solution"].arc_lengths_for(coefficient_values(settings)))
        for a in arcs:
            if self.mode == 'SCALE':
                _set_length(settings, a, 'LENGTH', self.factor, self.factor * float(current[a]))
            else:
                _set_length(settings, a, 'FLIP', -1.0, -float(current[a]))
        kind = "Length x%g" % self.factor if self.mode == 'SCALE' else "Flip"
        return self.done(settings, "%s constraint on arc(s) %s: click Generate Polycube to "
                         "apply" % (kind, ", ".join(map(str, arcs))))


class POLYCUBE_OT_keep_apart(_PolycubeOperator, bpy.types.Operator):
    """Keep the two selected parallel faces of the polycube on their current sides"""
    bl_idname = "polycube.keep_apart"
    bl_label = "Keep Apart"

    def run(self, context):
        obj, pcobj, entry, failed = _polycube_and_entry(self, context)
        if failed:
            return failed
        settings = obj.polycube
        fids = mesh_io.selected_face_ids(pcobj)
        patch = mesh_io.read_int_attribute(pcobj, "patch", 'FACE')
        ok = patch is not None and len(patch) == len(pcobj.data.polygons)
        patches = sorted(set(int(p) for p in patch[fids])) if ok else []
        if len(patches) != 2:
            return self.fail("Select faces of exactly two patches of '%s' (got %d)" % (
                pcobj.name, len(patches)), settings)
        i, j = patches
        axis = entry["patch_axis"]
        if axis[i] != axis[j]:
            return self.fail("Patches %d and %d are not parallel (%s vs %s)" % (
                i, j, AXIS_NAMES[axis[i]], AXIS_NAMES[axis[j]]), settings)
        off = np.asarray(entry["solution"].offsets_for(coefficient_values(settings)))
        if off[i] < off[j]:
            i, j = j, i
        for k in reversed(range(len(settings.constraints))):
            c = settings.constraints[k]
            if c.kind == 'SEPARATION' and {c.patch_a, c.patch_b} == {i, j}:
                settings.constraints.remove(k)
        c = settings.constraints.add()
        c.kind, c.patch_a, c.patch_b, c.lower = 'SEPARATION', i, j, settings.min_length
        return self.done(settings, "Keep apart: patch %d stays at least %g above patch %d "
                         "along %s: click Generate Polycube to apply"
                         % (i, c.lower, j, AXIS_NAMES[axis[i]]))


class POLYCUBE_OT_constraint_clear(_PolycubeOperator, bpy.types.Operator):
    """Remove constraints: of the selected polycube edges, one by index, or all"""
    bl_idname = "polycube.constraint_clear"
    bl_label = "Clear Constraints"

    index: IntProperty(name="Index", description="Constraint to remove (-1: those of the "
                       "selected edges, -2: all)", default=-1)

    def run(self, context):
        obj, problem = self.source(context)
        if problem:
            return self.fail(problem)
        settings = obj.polycube
        cons = settings.constraints
        if self.index == -2:
            n = len(cons)
            cons.clear()
        elif self.index >= 0:
            if self.index >= len(cons):
                return self.fail("No constraint #%d" % self.index, settings)
            cons.remove(self.index)
            n = 1
        else:
            pcobj = settings.polycube_object
            if pcobj is None:
                return self.fail("No polycube object: click Generate Polycube", settings)
            arcs = set(_selected_arcs(pcobj))
            if not arcs:
                return self.fail("Select edges of '%s' whose constraints to clear"
                                 % pcobj.name, settings)
            n = 0
            for k in reversed(range(len(cons))):
                if cons[k].kind in {'LENGTH', 'FLIP'} and cons[k].arc in arcs:
                    cons.remove(k)
                    n += 1
        settings.active_constraint = min(settings.active_constraint, max(len(cons) - 1, 0))
        return self.done(settings, "Removed %d constraint(s): click Generate Polycube to apply" % n)


# ---------------------------------------------------------------------------------------------
# The polycube mesh (Parameterize)

def _field(result, name, default=None):
    """A field of a core result, whether it comes back as an object or a dict."""
    if isinstance(result, dict):
        return result.get(name, default)
    return getattr(result, name, default)


def _frame_arrays(fr):
    return (np.asarray(fr["rotation"], dtype=np.float64), float(fr["scale"]),
            np.asarray(fr["translation"], dtype=np.float64))


def write_polycube_mesh(src, pcobj, param, data, frame, patch_axis):
    """Create or replace `<source>_polycube_mesh` from a Parameterization: the source's polygons
    (or the split triangles), Basis = the source shape in the polycube's local frame, shape key
    "Polycube" = the map, UV map "Polycube", patch attribute and axis materials."""
    settings = src.polycube
    V = np.asarray(_field(param, "V"), dtype=np.float64).reshape(-1, 3)
    Fp = np.asarray(_field(param, "F"), dtype=np.int64).reshape(-1, 3)
    V_mesh = np.asarray(_field(param, "V_mesh"), dtype=np.float64).reshape(-1, 3)
    uv = np.asarray(_field(param, "uv"), dtype=np.float64).reshape(-1, 2)
    face_patch = np.asarray(_field(param, "face_patch"), dtype=np.int64).ravel()
    R, scale, t = _frame_arrays(frame)
    basis = ((V_mesh - t) @ R) / scale     # inverse of x -> t + R (scale x)
    same_topology = (len(V) == len(data["V"]) and Fp.shape == data["F"].shape
                     and np.array_equal(Fp, data["F"]))
    name = "%s_polycube_mesh" % src.name
    obj = settings.mesh_object
    if obj is None or obj.type != 'MESH':
        obj = bpy.data.objects.get(name)
        if obj is not None and obj.type != 'MESH':
            obj = None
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
    axis = (np.asarray(patch_axis, dtype=np.int64)[polygon_patch] if len(polygon_patch)
            else polygon_patch)
    mesh_io.set_face_color_attribute(mesh, "axis_color",
                                     np.asarray(AXIS_COLORS, dtype=np.float32)[axis])
    for m in _polycube_materials():
        mesh.materials.append(m)
    mesh_io.set_material_indices(mesh, axis)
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
    for coll in src.users_collection:
        if obj.name not in coll.objects:
            coll.objects.link(obj)
    obj.matrix_world = pcobj.matrix_world.copy()
    obj.polycube.source_object = src
    settings.mesh_object = obj
    return obj


def store_quality(settings, param):
    settings.mesh_inverted = int(_field(param, "inverted", 0))
    settings.mesh_degenerate = int(_field(param, "degenerate", 0))
    settings.mesh_split_vertices = int(_field(param, "split_vertices", 0))
    for key in ("dirichlet_mean", "dirichlet_max", "area_ratio_mean", "area_ratio_max"):
        setattr(settings, "mesh_" + key, float(_field(param, key, 0.0)))


def _parameterize(pc, sol, data, coefficients):
    """(dict, errors): Solution.parameterize at the slider values; errors as a list of dicts
    (empty on success)."""
    c = np.asarray(coefficients, dtype=np.float64)
    try:
        res = sol.parameterize(data["V"], data["F"],
                               coefficients=c if len(c) and np.any(c) else None)
    except pc.PolycubeError as exc:
        return None, list(getattr(exc, "errors", [])) or [
            {"code": getattr(exc, "code", "Error"), "message": _message_of(exc)}]
    return res, []


class POLYCUBE_OT_parameterize(_PolycubeOperator, bpy.types.Operator):
    """Map the mesh bijectively onto its polycube: create or update <source>_polycube_mesh
    with a shape key "Polycube" (0 = source shape, 1 = on the polycube) and a UV map"""
    bl_idname = "polycube.parameterize"
    bl_label = "Parameterize"

    def run(self, context):
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return failed
        settings = obj.polycube
        pcobj = settings.polycube_object
        if pcobj is None or pcobj.type != 'MESH' or load_state(settings) is None:
            return self.fail("No polycube yet: click Generate Polycube first", settings)
        mobj = settings.mesh_object
        if mobj is not None and mobj.mode == 'EDIT':
            return self.fail("Leave Edit Mode of '%s' before parameterizing" % mobj.name,
                             settings)
        state = load_state(settings)
        if mesh_io.fingerprint(data) != state.get("fingerprint"):
            return self.fail("Mesh '%s' changed since the last Generate: click Generate "
                             "Polycube first" % obj.name, settings)
        entry, msg = get_solution(obj)
        if entry is None:
            return self.fail(msg, settings)
        if not settings.slider_valid:
            return self.fail("Cannot parameterize: the polycube is not valid (the sliders "
                             "left the valid region). Click Make Valid or Reset first",
                             settings)
        pc = native.module()
        notes = list(warnings)
        t0 = time.perf_counter()
        param, errors = _parameterize(pc, entry["solution"], data, coefficient_values(settings))
        ms = (time.perf_counter() - t0) * 1e3
        if errors or param is None:
            store_problems(settings, errors, 0, data)
            first = errors[0] if errors else {}
            return self.fail("Cannot parameterize: %s [%s]" % (
                first.get("message", "no result"), first.get("code", "?")), settings)
        inverted = int(_field(param, "inverted", 0))
        degenerate = int(_field(param, "degenerate", 0))
        if inverted or degenerate:
            store_quality(settings, param)
            return self.fail("Parameterization is not bijective: %d inverted and %d degenerate "
                             "triangle(s)" % (inverted, degenerate), settings)
        mobj = write_polycube_mesh(obj, pcobj, param, data, load_state(settings)["frame"],
                                   entry["patch_axis"])
        store_quality(settings, param)
        settings.mesh_stale = False
        settings.problems.clear()
        settings.status = (
            "Polycube mesh '%s': %d vertices (%d split), %d inverted, %d degenerate, "
            "Dirichlet %.3g mean / %.3g max, area ratio %.3g mean / %.3g max (%.0f ms)" % (
                mobj.name, len(mobj.data.vertices), settings.mesh_split_vertices,
                settings.mesh_inverted, settings.mesh_degenerate, settings.mesh_dirichlet_mean,
                settings.mesh_dirichlet_max, settings.mesh_area_ratio_mean,
                settings.mesh_area_ratio_max, ms))
        if notes:
            settings.status += " (" + "; ".join(notes) + ")"
        for n in notes:
            self.report({'WARNING'}, n)
        self.report({'INFO'}, settings.status)
        return {'FINISHED'}


# ---------------------------------------------------------------------------------------------
# Meshes from the polycube (Quad Mesh)

# Codes of the core that are not about the graph itself (the graph may be fine).
_NON_GRAPH_CODES = {"infeasible_constraints", "zero_length_arc", "self_intersection",
                    "invalid_argument"}


def mesher_inputs(src, data):
    """(solve keywords, message): the inputs Generate used, so that the meshers see the polycube
    the user sees: frame, permutation and energy of the last Generate, and its offsets at the
    slider values as targets. Without a Generate, the panel's settings (fitted afresh).
    Keywords are None when the stored polycube cannot be used (message says why). The
    constraints go along too, so the meshers' integer polycube keeps them in whole cells."""
    settings = src.polycube
    state = load_state(settings)
    if state is None:
        if len(settings.constraints):
            return None, ("%d constraint(s) not applied yet: click Generate Polycube first"
                          % len(settings.constraints))
        state = {"energy": settings.energy_kind, "min_length": float(settings.min_length),
                 "lengths": [], "separations": []}
        return _mesher_kwargs(state, None, refit=True), ""
    if mesh_io.fingerprint(data) != state.get("fingerprint"):
        return None, ("Mesh '%s' changed since the last Generate: click Generate Polycube "
                      "first" % src.name)
    if not settings.slider_valid:
        return None, ("The polycube is not valid (the sliders left the valid region): click "
                      "Make Valid or Reset first")
    targets = state.get("target_offsets")
    c = coefficient_values(settings)
    if (len(c) and np.any(c)) or state["lengths"] or state["separations"]:
        entry, msg = get_solution(src)
        if entry is None:
            return None, msg
        targets = np.asarray(entry["solution"].offsets_for(c), dtype=np.float64)
    return _mesher_kwargs(state, targets), ""


def _mesher_kwargs(state, targets, refit=False):
    """The solve inputs of Generate, fitted to `targets` (the polycube as the sliders show it);
    the constraints also reach the integer polycube, so lengths stay whole cells."""
    return _solve_kwargs(state, target_offsets=targets, refit=refit)


def mesher_failure(op, src, exc, data, what, hint=""):
    """Report a PolycubeError / ValueError of a mesher: problems stored on the source (graph
    errors also mark the graph invalid, for the Layout Graph panel). `hint` is added to the
    message of a failure that is not about the graph."""
    settings = src.polycube
    code = getattr(exc, "code", "")
    errors = list(getattr(exc, "errors", []))
    if not code:   # ValueError: a bad option, checked before the core runs
        return op.fail("Cannot build the %s: %s" % (what, exc), settings)
    store_problems(settings, errors, getattr(exc, "omitted", 0), data)
    if code not in _NON_GRAPH_CODES:
        settings.validated, settings.graph_ok = True, False
        n = len(settings.problems) + settings.problems_omitted
        return op.fail("Cannot build the %s: invalid graph, %d problem(s), first: %s [%s]" % (
            what, n, _message_of(exc), code), settings)
    if code == "infeasible_constraints":
        hint = (" (a cell larger than the shortest polycube edge cannot keep the constraints: "
                "use a smaller cell size or more faces)")
    return op.fail("Cannot build the %s: %s [%s]%s" % (what, _message_of(exc), code, hint),
                   settings)


def mesher_succeeded(settings, res):
    """A mesher solved the graph: its statistics, and no problems left."""
    store_stats(settings, res["solution"])
    settings.validated, settings.graph_ok = True, True
    settings.problems.clear()


def output_object(src, current, name):
    """The object to (re)use for a mesher output: `current` (the pointer on the source), else
    an existing mesh object called `name`, else None (create one)."""
    if current is not None and current.type == 'MESH':
        return current
    obj = bpy.data.objects.get(name)
    return obj if obj is not None and obj.type == 'MESH' else None


def replace_mesh(src, obj, name, mesh):
    """Give `mesh` to `obj` (created when None) in the source's space and collections; the old
    mesh is removed when nothing else uses it."""
    old = None
    if obj is None:
        obj = bpy.data.objects.new(name, mesh)
        obj.show_wire = True      # it lies on the source's surface: show its edges
    else:
        old = obj.data
        obj.data = mesh
    if old is not None and old.users == 0:
        bpy.data.meshes.remove(old)
        mesh.name = name
    for coll in src.users_collection:
        if obj.name not in coll.objects:
            coll.objects.link(obj)
    obj.matrix_world = src.matrix_world.copy()
    obj.polycube.source_object = src
    return obj


def write_quad_object(src, res):
    """Create or replace `<source>_quads` from a quad_mesh result: the quads in the source's
    local space, a patch and an axis colour per face, the polycube corners as a point attribute
    `corner` (node index, -1 elsewhere)."""
    settings = src.polycube
    name = "%s_quads" % src.name
    V = np.asarray(res["V"], dtype=np.float64).reshape(-1, 3)
    Q = np.asarray(res["Q"], dtype=np.int32).reshape(-1, 4)
    face_patch = np.asarray(res["face_patch"], dtype=np.int64).ravel()
    mesh = bpy.data.meshes.new(name)
    mesh_io.build_loop_mesh(mesh, V, Q.ravel(), np.full(len(Q), 4, dtype=np.int32), flat=False)
    mesh_io.set_int_attribute(mesh, "patch", 'FACE', face_patch)
    corner = np.full(len(V), -1, dtype=np.int32)
    nv = np.asarray(res["node_vertex"], dtype=np.int64).ravel()
    corner[nv[(nv >= 0) & (nv < len(V))]] = np.flatnonzero((nv >= 0) & (nv < len(V)))
    mesh_io.set_int_attribute(mesh, "corner", 'POINT', corner)
    patch_axis = np.asarray(res["solution"].patch_axis, dtype=np.int64)
    axis = patch_axis[face_patch] if len(face_patch) else face_patch
    mesh_io.set_face_color_attribute(mesh, "axis_color",
                                     np.asarray(AXIS_COLORS, dtype=np.float32)[axis])
    for m in _polycube_materials():
        mesh.materials.append(m)
    mesh_io.set_material_indices(mesh, axis)
    obj = replace_mesh(src, output_object(src, settings.quad_object, name), name, mesh)
    settings.quad_object = obj
    return obj


def store_quad_quality(settings, res):
    settings.quad_faces = int(res["faces"])
    settings.quad_vertices = int(res["vertices"])
    settings.quad_coarse_faces = int(res["coarse_faces"])
    settings.quad_irregular = int(res["irregular"])
    settings.quad_min_scaled_jacobian = float(res["min_scaled_jacobian"])
    settings.quad_turned_over = int(res["turned_over"])
    settings.quad_mean_scaled_jacobian = float(res["mean_scaled_jacobian"])
    settings.quad_hausdorff = float(res["hausdorff"])
    settings.quad_cell = float(res["size"])
    settings.quad_time_ms = float(res["time_ms"]["total"])


class POLYCUBE_OT_quad_mesh(_PolycubeOperator, bpy.types.Operator):
    """Quad mesh of the source through its polycube (unit cells refined with OpenSubdiv and
    pulled back onto the surface): create or update <source>_quads"""
    bl_idname = "polycube.quad_mesh"
    bl_label = "Quad Mesh"

    def run(self, context):
        obj, data, kwargs, warnings, failed = self.mesher_data(context, "quad_object",
                                                               "quad meshing")
        if failed:
            return failed
        settings = obj.polycube
        level = int(settings.quad_level)
        if settings.quad_sizing == 'FACES':
            kwargs["faces"] = int(settings.quad_target_faces)
            estimate = float(settings.quad_target_faces)
        else:
            kwargs["size"] = float(settings.quad_cell_size)
            # Unit cells cover about the surface (local units: bbox diagonal 1).
            d = mesh_io.bbox_diagonal(data["V"])
            estimate = (mesh_io.surface_area(obj.data) / max(d * d, 1e-300)
                        / kwargs["size"] ** 2 * 4.0 ** level)
        if estimate > MAX_QUADS:
            return self.fail("About %.3g quads would be made (at most %d): use a larger cell "
                             "size, fewer faces or fewer subdivisions" % (estimate, MAX_QUADS),
                             settings)
        pc = native.module()
        try:
            res = pc.quad_mesh(data["V"], data["F"], data["seams"],
                               level=level,
                               scheme=settings.quad_scheme,
                               untangle=bool(settings.quad_untangle), **kwargs)
        except (pc.PolycubeError, ValueError) as exc:
            return mesher_failure(self, obj, exc, data, "quad mesh")
        qobj = write_quad_object(obj, res)
        mesher_succeeded(settings, res)
        store_quad_quality(settings, res)
        settings.quad_stale = False
        settings.status = (
            "Quad mesh '%s': %d quads (%d cells, level %d), %d irregular vertices, scaled "
            "Jacobian %.3f min / %.3f mean, Hausdorff %.3g (%.0f ms)" % (
                qobj.name, settings.quad_faces, settings.quad_coarse_faces, settings.quad_level,
                settings.quad_irregular, settings.quad_min_scaled_jacobian,
                settings.quad_mean_scaled_jacobian, settings.quad_hausdorff,
                settings.quad_time_ms))
        notes = list(warnings) + coarse_cell_notes(settings, res)
        if notes:
            settings.status += " (" + "; ".join(notes) + ")"
        for n in notes:
            self.report({'WARNING'}, n)
        self.report({'INFO'}, settings.status)
        return {'FINISHED'}


def coarse_cell_notes(settings, res):
    """Warnings when the cells are too coarse for the polycube: every arc keeps at least one
    cell, so arcs shorter than a cell are stretched, and the quads may fold."""
    sol = res["solution"]
    lengths = np.abs(np.asarray(sol.arc_lengths_for(np.zeros(int(sol.dimension))),
                                dtype=np.float64))
    shortest = float(lengths.min()) if len(lengths) else 0.0
    cell = float(res["size"])
    notes = []
    if settings.quad_min_scaled_jacobian <= 0:
        notes.append("some quads are folded (min scaled Jacobian %.3f)"
                     % settings.quad_min_scaled_jacobian)
    if settings.quad_turned_over:
        notes.append("%d quad(s) face away from the surface" % settings.quad_turned_over)
    if res["onto_solution"]:
        notes.append("the map onto the rounded polycube folded, so the quads went through the "
                     "polycube's own map")
    if shortest > 0 and cell > shortest:
        notes.append("the cell (%.4g) is longer than the shortest polycube edge (%.4g), which "
                     "was stretched to one cell" % (cell, shortest))
    if notes:
        notes[-1] += ": use a smaller cell size or more faces"
    return notes


# ---------------------------------------------------------------------------------------------
# Hex Mesh

class Progress:
    """The window manager's progress bar and the workspace's status text while an operator
    works; both only with a window (in background mode there is neither, and nothing happens
    but the messages collected in `messages`)."""

    def __init__(self, context, steps, ui=None):
        ui = not bpy.app.background if ui is None else ui
        self.wm = context.window_manager if ui else None
        self.workspace = getattr(context, "workspace", None) if ui else None
        self.messages = []
        if self.wm is not None:
            self.wm.progress_begin(0, steps)

    def step(self, value, message):
        self.messages.append(message)
        if self.wm is not None:
            self.wm.progress_update(value)
        if self.workspace is not None:
            self.workspace.status_text_set(message)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.wm is not None:
            self.wm.progress_end()
        if self.workspace is not None:
            self.workspace.status_text_set(None)
        return False


def _jacobian_material():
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
    face the FLOAT attribute `scaled_jacobian` (the minimum over its hexes) and the INT
    attribute `hex_count` (1 on the boundary, 2 inside), coloured by the Jacobian material."""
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
    mesh_io.set_int_attribute(mesh, "hex_count", 'FACE', 1 + (hexes[:, 1] >= 0))
    mesh.materials.append(_jacobian_material())
    obj = replace_mesh(src, output_object(src, settings.hex_object, name), name, mesh)
    settings.hex_object = obj
    return obj


def write_hex_file(pc, path, res):
    """Write the hexes to `path` (.mesh / .vtk) with the core's writer. Raises ValueError."""
    pc.write_hex_mesh(path, np.asarray(res["V"], dtype=np.float64),
                      np.asarray(res["H"], dtype=np.int32))


def store_hex_quality(settings, res, written):
    settings.hex_hexes = int(res["hexes"])
    settings.hex_vertices = int(res["vertices"])
    settings.hex_min_scaled_jacobian = float(res["min_scaled_jacobian"])
    settings.hex_mean_scaled_jacobian = float(res["mean_scaled_jacobian"])
    settings.hex_inverted = int(res["inverted"])
    settings.hex_hausdorff = float(res["hausdorff"])
    settings.hex_cell = float(res["size"])
    settings.hex_time_ms = float(res["time_ms"]["total"])
    settings.hex_written = written
    settings.hex_stale = False


def hex_estimate(settings, obj, data):
    """About how many hexes the sizing makes: the surface cells (as Quad Mesh counts them), the
    padding layer on them and the cells of a cube with that surface inside."""
    if settings.hex_sizing == 'CELLS':
        surface = float(settings.hex_target_cells)
    else:
        d = mesh_io.bbox_diagonal(data["V"])
        surface = (mesh_io.surface_area(obj.data) / max(d * d, 1e-300)
                   / float(settings.hex_cell_size) ** 2)
    return surface * float(settings.hex_padding) + (surface / 6.0) ** 1.5


class POLYCUBE_OT_hex_mesh(_PolycubeOperator, bpy.types.Operator):
    """All-hex mesh of the source's interior through its polycube (unit cells, padding layer,
    volume map): create or update <source>_hex, coloured by scaled Jacobian, and write the
    file when a path is set"""
    bl_idname = "polycube.hex_mesh"
    bl_label = "Hex Mesh"

    def run(self, context):
        obj, data, kwargs, warnings, failed = self.mesher_data(context, "hex_object",
                                                               "hex meshing")
        if failed:
            return failed
        settings = obj.polycube
        path = bpy.path.abspath(settings.hex_filepath) if settings.hex_filepath.strip() else ""
        if path:
            problem = hex_io.path_problem(path)
            if problem:
                return self.fail("Cannot write the hex mesh: %s" % problem, settings)
        estimate = hex_estimate(settings, obj, data)
        if estimate > MAX_HEXES:
            return self.fail("About %.3g hexes would be made (at most %d): use a larger cell "
                             "size or fewer cells" % (estimate, MAX_HEXES), settings)
        if settings.hex_sizing == 'CELLS':
            kwargs["cells"] = int(settings.hex_target_cells)
        else:
            kwargs["size"] = float(settings.hex_cell_size)
        pc = native.module()
        with Progress(context, 3) as progress:
            progress.step(0, "Hex meshing '%s': tetrahedra, volume map, cells (about %.3g "
                          "hexes)..." % (obj.name, estimate))
            try:
                res = pc.hex_mesh(data["V"], data["F"], data["seams"],
                                  padding=bool(settings.hex_padding), **kwargs)
            except (pc.PolycubeError, ValueError) as exc:
                return mesher_failure(self, obj, exc, data, "hex mesh",
                                      " (try another cell size or cell count)")
            if path:
                progress.step(1, "Writing %d hexes to '%s'..." % (int(res["hexes"]), path))
                try:
                    write_hex_file(pc, path, res)
                except (OSError, ValueError, RuntimeError) as exc:
                    return self.fail("Cannot write the hex mesh to '%s': %s" % (path, exc),
                                     settings)
            progress.step(2, "Building '%s_hex'..." % obj.name)
            hobj = write_hex_object(obj, res)
            progress.step(3, "Done")
        mesher_succeeded(settings, res)
        store_hex_quality(settings, res, path)
        settings.status = (
            "Hex mesh '%s': %d hexes, %d vertices, scaled Jacobian %.3f min / %.3f mean, "
            "%d inverted, Hausdorff %.3g (%.0f ms)%s" % (
                hobj.name, settings.hex_hexes, settings.hex_vertices,
                settings.hex_min_scaled_jacobian, settings.hex_mean_scaled_jacobian,
                settings.hex_inverted, settings.hex_hausdorff, settings.hex_time_ms,
                (", written to '%s'" % path) if path else ""))
        notes = list(warnings)
        if settings.hex_inverted:
            notes.append("%d hexes are inverted (min scaled Jacobian %.3f): use a smaller cell "
                         "size or more cells" % (settings.hex_inverted,
                                                 settings.hex_min_scaled_jacobian))
        if notes:
            settings.status += " (" + "; ".join(notes) + ")"
        for n in notes:
            self.report({'WARNING'}, n)
        self.report({'INFO'}, settings.status)
        return {'FINISHED'}


# ---------------------------------------------------------------------------------------------
# Automatic layout graph (Propose Seams)

class POLYCUBE_OT_fill_small_handles(_PolycubeOperator, bpy.types.Operator):
    """Cut the handles within balls below Max Area of the surface (those Propose Seams names)
    and cap both sides. Changes the mesh: vertices are renumbered, UV maps and attributes
    dropped, seams kept where their edges remain (Ctrl+Z restores it)"""
    bl_idname = "polycube.fill_small_handles"
    bl_label = "Fill Small Handles"

    def run(self, context):
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return failed
        settings = obj.polycube
        if obj.mode == 'EDIT':
            return self.fail("Leave Edit Mode of '%s' before filling its handles" % obj.name,
                             settings)
        if data["num_polygons"] != len(data["F"]):
            return self.fail("'%s' has polygons that are no triangles: triangulate it (Face > "
                             "Triangulate Faces) first; mesh unchanged" % obj.name, settings)
        res = native.module().fill_small_handles(data["V"], data["F"],
                                                 max_area=float(settings.fill_max_area))
        if res["errors"]:
            store_problems(settings, list(res["errors"]), 0, data)
            return self.fail("Cannot fill handles: %s; mesh unchanged"
                             % res["errors"][0]["message"], settings)
        if res["filled"] == 0:
            return self.fail("'%s' has no handle within %.3g of its area; mesh unchanged"
                             % (obj.name, settings.fill_max_area), settings)
        old = np.asarray(res["old_vertex"])
        new_of_old = np.full(len(data["V"]), -1, dtype=np.int64)
        new_of_old[old[old >= 0]] = np.flatnonzero(old >= 0)
        seams = new_of_old[np.asarray(data["seams"], dtype=np.int64).reshape(-1, 2)]
        seams = seams[(seams >= 0).all(axis=1)]
        mesh_io.build_polygon_mesh(obj.data, res["V"], list(res["F"]), flat=False)
        ids = mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(obj.data), seams)
        mesh_io.set_seams(obj, ids[ids >= 0], True)
        settings.problems.clear()
        settings.validated = False
        return self.done(settings, "Filled %d small handle(s) of '%s': the genus drops by as "
                         "many; propose seams again" % (int(res["filled"]), obj.name))


class POLYCUBE_OT_propose_seams(_PolycubeOperator, bpy.types.Operator):
    """Propose a layout graph automatically and mark it as seams, then validate it. Seams
    already marked are kept and built around unless "Replace existing seams" is on"""
    bl_idname = "polycube.propose_seams"
    bl_label = "Propose Seams"

    def run(self, context):
        obj, data, warnings, failed = self.source_data(context)
        if failed:
            return failed
        settings = obj.polycube
        for w in warnings:
            self.report({'WARNING'}, w)
        replace = bool(settings.proposal_replace)
        existing = data["seams"]
        locked = None if replace or len(existing) == 0 else existing
        pc = native.module()
        t0 = time.perf_counter()
        wm = context.window_manager
        wm.progress_begin(0, int(settings.proposal_attempts))  # the cursor counts attempts
        try:
            res = pc.propose(data["V"], data["F"], locked_seams=locked,
                             detail=float(settings.proposal_detail),
                             attempts=int(settings.proposal_attempts),
                             progress=lambda done, total: wm.progress_update(done))
        except (pc.PolycubeError, ValueError) as exc:
            store_problems(settings, list(getattr(exc, "errors", [])),
                           getattr(exc, "omitted", 0), data)
            return self.fail("Cannot propose seams: %s" % _message_of(exc), settings)
        finally:
            wm.progress_end()
        ms = (time.perf_counter() - t0) * 1e3
        if float(_field(res, "fill_area", 0.0)) > 0:  # the handles it names, for Fill Small Handles
            settings.fill_max_area = float(_field(res, "fill_area"))
        if not bool(_field(res, "valid", False)):
            errors = list(_field(res, "errors", None) or [])
            store_problems(settings, errors, 0, data)
            settings.validated, settings.graph_ok = True, False
            return self.fail("No valid layout graph found%s; seams left unchanged%s" % (
                ": " + str(errors[0].get("message", "")) if errors else "",
                " (the proposal kept the %d marked; Replace existing seams discards them)"
                % len(existing) if locked is not None else ""), settings)
        pairs = np.asarray(_field(res, "seams"), dtype=np.int64).reshape(-1, 2)
        ids = mesh_io.edge_ids_of_pairs(data["edges"], pairs)
        if (ids < 0).any():
            return self.fail(
                "%d proposed graph edge(s) are diagonals of polygons: triangulate '%s' "
                "(Face > Triangulate Faces) and propose again; seams left unchanged"
                % (int((ids < 0).sum()), obj.name), settings)
        kept = len(existing) if locked is not None else 0
        if replace:
            mesh_io.set_seams(obj, None, False)
        before = set(int(e) for e in data["seam_edges"]) if not replace else set()
        mesh_io.set_seams(obj, ids, True)
        added = len(set(int(e) for e in ids) - before)
        attempts = int(_field(res, "attempts", 1))
        prefix = ("Proposed %d graph edge(s) (%s), %d charts, %d corners, detail %.2f%s "
                  "(%.0f ms). " % (
                      len(ids), ("%d kept, %d added" % (kept, added)) if locked is not None
                      else ("replacing %d" % len(existing)) if len(existing) else "new",
                      int(_field(res, "charts", 0)), int(_field(res, "corners", 0)),
                      float(_field(res, "detail", settings.proposal_detail)),
                      ", %d attempts" % attempts if attempts > 1 else "", ms))
        handles = []  # of a valid layout that does not go through: the handles that may be why
        if not bool(_field(res, "maps", True)):
            problems = (list(_field(res, "embedding_errors", None) or [])
                        + list(_field(res, "map_errors", None) or []))
            handles = [e for e in problems if e.get("code") == "patch_with_handle"]
            warning = "The layout %s%s; edit the seams or try another detail." % (
                "embeds but its map folds" if _field(res, "embeds", False)
                else "does not embed as a valid polycube",
                " (" + str(problems[0].get("message", "")) + ")" if problems else "")
            self.report({'WARNING'}, warning)
            prefix += warning + " "
        data, warnings, problem = read_source_checked(obj)
        if problem:
            return self.fail(problem, settings)
        result = validate_source(self, obj, data, warnings, prefix=prefix)
        if handles and settings.graph_ok:  # listed for Select and Fill Small Handles
            store_problems(settings, handles, 0, data)
        return result


_classes = (POLYCUBE_OT_mark_graph, POLYCUBE_OT_clear_graph, POLYCUBE_OT_validate,
            POLYCUBE_OT_select_problem, POLYCUBE_OT_generate, POLYCUBE_OT_reset_sliders,
            POLYCUBE_OT_make_valid, POLYCUBE_OT_constraint_length, POLYCUBE_OT_keep_apart,
            POLYCUBE_OT_constraint_clear, POLYCUBE_OT_parameterize,
            POLYCUBE_OT_fill_small_handles, POLYCUBE_OT_propose_seams, POLYCUBE_OT_quad_mesh,
            POLYCUBE_OT_hex_mesh)


def register():
    for c in _classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
    _CACHE.clear()
