# Operators of the layout graph, the polycube, its sliders and constraints (the meshers are in
# mesher_operators.py): slim glue over state (cache, persistence) and writers (objects).

import json
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import mesh_io, mesher_operators, native, state, writers
from .operator_base import Failure, PolycubeOperator, validate_source
from .writers import AXIS_NAMES


class _OnPolycube(PolycubeOperator):
    """The operators that need a generated polycube."""

    @classmethod
    def unavailable_for(cls, src):
        if src.polycube.polycube_object is None or not src.polycube.state_json:
            return "No polycube yet: click Generate Polycube"
        return None


def publish_solution(src, entry, st, data):
    """A fresh solution: stored on the source, its polycube object written at the sliders."""
    state.store_solution(src, entry, st, data)
    writers.write_polycube_object(src, entry)
    writers.apply_coefficients(src)


# ---------------------------------------------------------------------------------------------
# Layout graph

class POLYCUBE_OT_mark_graph(PolycubeOperator, bpy.types.Operator):
    """Mark the selected edges as graph edges (seams) of the polycube layout"""
    bl_idname = "polycube.mark_graph"
    bl_label = "Polycube: Mark Graph Edges"

    def run(self, context):
        obj = self.source(context)
        ids = mesh_io.selected_edge_ids(obj)
        if len(ids) == 0:
            raise Failure("No edges selected: select the graph edges in Edit Mode",
                          obj.polycube)
        mesh_io.set_seams(obj, ids, True)
        return self.done(obj.polycube, "Marked %d edge(s) as graph edges" % len(ids))


class POLYCUBE_OT_clear_graph(PolycubeOperator, bpy.types.Operator):
    """Clear graph edges (seams) of the mesh: the selected ones, or all of them"""
    bl_idname = "polycube.clear_graph"
    bl_label = "Polycube: Clear Graph Edges"

    selected: BoolProperty(name="Selected Only", description="Clear only the selected edges "
                           "(off: every graph edge of the mesh)", default=False)

    def run(self, context):
        obj = self.source(context)
        settings = obj.polycube
        if self.selected:
            ids = mesh_io.selected_edge_ids(obj)
            if len(ids) == 0:
                raise Failure("No edges selected: select the graph edges to clear in Edit Mode",
                              settings)
            mesh_io.set_seams(obj, ids, False)
            message = "Cleared %d selected edge(s)" % len(ids)
        else:
            mesh_io.set_seams(obj, None, False)
            message = "Graph cleared: no graph edges left"
        settings.validated = False
        settings.graph_ok = False
        settings.problems.clear()
        return self.done(settings, message)


class POLYCUBE_OT_export_obj(ExportHelper, PolycubeOperator, bpy.types.Operator):
    """Export the mesh with its layout graph: Wavefront OBJ, the graph edges (seams) as 'l'
    elements, in the object's own coordinates, as File > Import > Polycube OBJ and the command
    line read it"""
    bl_idname = "polycube.export_obj"
    bl_label = "Polycube: Export OBJ with Layout Graph"

    filename_ext = ".obj"
    filter_glob: StringProperty(default="*.obj", options={'HIDDEN'})

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        loops, sizes = mesh_io.read_polygons(obj.data)
        polygons = np.split(loops, np.cumsum(sizes)[:-1])
        path = bpy.path.abspath(self.filepath)
        try:
            native.module().write_obj(path, data["V"], polygons, data["seams"])
        except ValueError as exc:
            raise Failure("Cannot export '%s': %s" % (obj.name, exc), settings)
        notes = list(warnings)
        if len(data["seams"]) == 0:
            notes.append("'%s' has no graph edges: the file has no 'l' elements" % obj.name)
        return self.done(settings, "Exported '%s' to '%s': %d vertices, %d faces, %d graph "
                         "edges" % (obj.name, path, len(data["V"]), len(sizes),
                                    len(data["seams"])), notes)


class POLYCUBE_OT_validate(PolycubeOperator, bpy.types.Operator):
    """Check the seam graph: counts of nodes, arcs, patches, genus, inner loops and the
    dimension of the shape space, or every problem found"""
    bl_idname = "polycube.validate"
    bl_label = "Polycube: Validate Graph"

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        return validate_source(self, obj, data, warnings)


class POLYCUBE_OT_select_problem(PolycubeOperator, bpy.types.Operator):
    """Select the vertices, edges and faces of this problem in Edit Mode"""
    bl_idname = "polycube.select_problem"
    bl_label = "Polycube: Select Problem"

    index: IntProperty(name="Problem", default=0)

    def run(self, context):
        obj = self.source(context)
        settings = obj.polycube
        if not 0 <= self.index < len(settings.problems):
            raise Failure("No problem #%d: validate again" % self.index, settings)
        try:
            el = json.loads(settings.problems[self.index].elements)
        except ValueError:
            el = {}
        mesh = obj.data
        verts = [v for v in el.get("vertices", ()) if v < len(mesh.vertices)]
        edges = [e for e in el.get("edges", ()) if e < len(mesh.edges)]
        faces = [f for f in el.get("faces", ()) if f < len(mesh.polygons)]
        if not (verts or edges or faces):
            raise Failure("This problem names no mesh elements", settings)
        nv, ne = select_in_edit_mode(context, obj, verts, edges, faces)
        settings.active_problem = self.index
        self.report({'INFO'}, "Selected %d vertices, %d edges, %d faces of: %s" % (
            nv, ne, len(faces), settings.problems[self.index].code))
        return {'FINISHED'}


def select_in_edit_mode(context, obj, verts, edges, faces):
    """Make `obj` active in Edit Mode with exactly these elements selected (edges and faces
    bring their vertices, faces their edges, so that every select mode shows them, the mode
    the finest given); the counts of vertices and edges selected."""
    mesh = obj.data
    ev = mesh_io.edge_pairs(mesh)
    vset = set(verts)
    eset = set(edges)
    if len(edges):
        vset.update(ev[edges].ravel().tolist())
    for f in faces:
        poly = mesh.polygons[f]
        vset.update(poly.vertices)
        eset.update(mesh.loops[li].edge_index
                    for li in range(poly.loop_start, poly.loop_start + poly.loop_total))
    active = context.view_layer.objects.active
    if active is not None and active is not obj and active.mode == 'EDIT':
        bpy.ops.object.mode_set(mode='OBJECT')
    if obj.mode != 'EDIT':
        for other in context.selected_objects:  # only obj enters Edit Mode
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        bpy.ops.object.mode_set(mode='EDIT')
    context.tool_settings.mesh_select_mode = (not (len(edges) or len(faces)),
                                              bool(len(edges)) and not len(faces), bool(len(faces)))
    mesh_io.set_selection(obj, sorted(vset), sorted(eset), faces)
    return len(vset), len(eset)


class POLYCUBE_OT_select_bad_cells(PolycubeOperator, bpy.types.Operator):
    """Select in Edit Mode of the quad or hex mesh its bad cells: the quads with a corner
    Jacobian <= 0 (folded over the source or not convex), the faces of the inverted hexes and
    the boundary faces folded over the source"""
    bl_idname = "polycube.select_bad_cells"
    bl_label = "Polycube: Select Bad Cells"

    output: EnumProperty(name="Mesh", default='QUADS', items=(
        ('QUADS', "Quads", "The quad mesh's quads folded over the source or not convex"),
        ('HEX', "Hexes", "The faces of the hex mesh's inverted hexes and its boundary faces "
         "folded over the source")))

    # Per output: its group on Object.polycube, the face attributes (written with it) whose
    # least <= 0 marks a bad face, and what such faces are.
    _BAD = {'QUADS': ("quads", ("scaled_jacobian", "surface_jacobian"),
                      "quads fold over the source or are not convex"),
            'HEX': ("hex", ("scaled_jacobian", "surface_jacobian"),
                    "faces of inverted hexes or folded over the source")}

    def run(self, context):
        settings = self.source(context).polycube
        group, names, what = self._BAD[self.output]
        obj = getattr(settings, group).object
        if obj is None:
            raise Failure("No %s mesh yet: make it first" % ("quad" if group == "quads" else "hex"),
                          settings)
        if not obj.visible_get():
            raise Failure("'%s' is hidden: show it to select its cells" % obj.name, settings)
        values = [mesh_io.read_float_attribute(obj, n, 'FACE') for n in names]
        if any(v is None or len(v) != len(obj.data.polygons) for v in values):
            raise Failure("'%s' has lost its per-face Jacobians (was it edited?): make it again"
                          % obj.name, settings)
        bad = np.flatnonzero(np.fmin.reduce(values) <= 0)  # NaN: no such figure there
        if not len(bad):
            raise Failure("No %s in '%s': nothing to select" % (what, obj.name), settings)
        select_in_edit_mode(context, obj, [], [], bad.tolist())
        self.report({'INFO'}, "Selected %d %s in '%s'" % (len(bad), what, obj.name))
        return {'FINISHED'}


# ---------------------------------------------------------------------------------------------
# The polycube

class POLYCUBE_OT_generate(PolycubeOperator, bpy.types.Operator):
    """Solve for the polycube of the seam graph and create or update <source>_polycube"""
    bl_idname = "polycube.generate"
    bl_label = "Generate Polycube"

    refit: BoolProperty(name="Refit", description="Fit rotation and axis permutation again "
                        "instead of keeping the frame of the last Generate", default=False)

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        if len(data["seams"]) == 0:
            raise Failure(state.NO_GRAPH, settings)
        pcobj = settings.polycube_object
        if pcobj is not None and pcobj.mode == 'EDIT':
            if context.view_layer.objects.active is not pcobj:
                raise Failure("Leave Edit Mode of '%s' before generating" % pcobj.name,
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
        old = state.load_state(settings)
        fp = mesh_io.fingerprint(data)
        refit = self.refit or old is None
        if old is not None and old.get("fingerprint") != fp:
            refit = True
            notes.append("mesh changed since the last Generate: refitted")
            if len(settings.constraints):
                notes.append("%d constraint(s) cleared" % len(settings.constraints))
                settings.constraints.clear()
        lengths, separations = state.constraint_inputs(settings)
        st = {"energy": settings.solve.energy, "min_length": float(settings.solve.min_length),
              "lengths": lengths, "separations": separations, "target_offsets": None,
              "frame": None if refit else old.get("frame"),
              "permutation": None if refit else old.get("permutation")}
        pc = native.module()
        t0 = time.perf_counter()
        try:
            sol = state.solve(data, st, refit=refit)
        except pc.PolycubeError as exc:
            state.store_problems(settings, list(getattr(exc, "errors", [])),
                                 getattr(exc, "omitted", 0), data)
            settings.graph_ok = exc.code in ("infeasible_constraints", "invalid_argument")
            raise Failure("Cannot generate: %s [%s]" % (state.message_of(exc), exc.code),
                          settings)
        except ValueError as exc:
            raise Failure("Cannot generate: %s" % exc, settings)
        ms = (time.perf_counter() - t0) * 1e3
        if sol.reoriented:
            notes.append("the mesh's faces point inward: solved as if reversed (Recalculate "
                         "Outside fixes the mesh itself)")
        publish_solution(obj, state.entry_of(sol, st["min_length"]), st, data)
        return self.done(settings, "Polycube '%s': %d nodes, %d arcs, %d patches, dimension "
                         "%d, energy %.4g, %s (%.0f ms)" % (
                             settings.polycube_object.name, settings.nodes, settings.arcs,
                             settings.patches, settings.dimension, settings.energy,
                             "valid" if sol.valid else "NOT valid", ms),
                         notes, 'INFO' if sol.valid else 'WARNING')


class POLYCUBE_OT_reset_sliders(_OnPolycube, bpy.types.Operator):
    """Set every slider to 0: the optimal fit"""
    bl_idname = "polycube.reset_sliders"
    bl_label = "Polycube: Reset Sliders"

    def run(self, context):
        obj = self.source(context)
        settings = obj.polycube
        state.reset_coefficients(settings)
        if not writers.apply_coefficients(obj):
            raise Failure(settings.slider_message, settings)
        return self.done(settings, "Sliders reset to the optimal fit%s" % (
            "" if settings.valid else " (NOT valid: edit the graph or the constraints)"),
            level='INFO' if settings.valid else 'WARNING')


class POLYCUBE_OT_make_valid(_OnPolycube, bpy.types.Operator):
    """Re-solve with the current offsets as targets (same frame and permutation) and reset
    the sliders to the new solution"""
    bl_idname = "polycube.make_valid"
    bl_label = "Polycube: Make Valid"

    def run(self, context):
        obj = self.source(context)
        settings = obj.polycube
        pcobj = settings.polycube_object
        if pcobj.mode == 'EDIT':
            raise Failure("Leave Edit Mode of '%s' before making it valid" % pcobj.name,
                          settings)
        entry, msg = state.get_solution(obj)
        if entry is None:
            raise Failure(msg, settings)
        data, warnings, problem = state.read_source_checked(obj)
        if problem:
            raise Failure(problem, settings)
        st = state.load_state(settings)
        targets = np.asarray(entry["solution"].offsets_for(state.coefficient_values(settings)),
                             dtype=np.float64)
        pc = native.module()
        try:
            sol = state.solve(data, st, target_offsets=targets)
        except pc.PolycubeError as exc:
            raise Failure("Cannot make valid: %s [%s]" % (state.message_of(exc), exc.code),
                          settings)
        if not sol.valid:   # kept as it was: Reset still returns to the optimal fit
            raise Failure("Cannot make valid: the polycube re-solved from the slider shape is "
                          "still NOT valid; sliders unchanged (Reset returns to the optimal "
                          "fit)", settings)
        st["target_offsets"] = [float(x) for x in targets]
        publish_solution(obj, state.entry_of(sol, st["min_length"]), st, data)
        return self.done(settings, "Re-solved from the slider shape: valid")


# ---------------------------------------------------------------------------------------------
# Constraints

def _polycube_and_entry(op, context):
    """(source, polycube object, entry) for the constraint operators."""
    obj = op.source(context)
    settings = obj.polycube
    pcobj = settings.polycube_object
    if pcobj is None:
        raise Failure("No polycube object: click Generate Polycube", settings)
    entry, msg = state.get_solution(obj)
    if entry is None:
        raise Failure(msg, settings)
    return obj, pcobj, entry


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


class POLYCUBE_OT_constraint_length(_OnPolycube, bpy.types.Operator):
    """Prescribe the length of the selected polycube edges: k times their current length,
    or flip their direction (Generate applies it)"""
    bl_idname = "polycube.constraint_length"
    bl_label = "Polycube: Edge Length Constraint"

    mode: EnumProperty(name="Mode", items=[("SCALE", "Scale", "k times the current length"),
                                          ("FLIP", "Flip", "Reverse the direction")],
                       default="SCALE")
    factor: FloatProperty(name="k", description="Length factor", default=2.0, min=1e-3,
                          soft_max=10.0)

    def run(self, context):
        obj, pcobj, entry = _polycube_and_entry(self, context)
        settings = obj.polycube
        arcs = _selected_arcs(pcobj)
        if not arcs:
            raise Failure("Select an edge of '%s' that is an arc (chords splitting faces with "
                          "holes are not arcs)" % pcobj.name, settings)
        current = np.asarray(entry["solution"].arc_lengths_for(
            state.coefficient_values(settings)))
        for a in arcs:
            if self.mode == 'SCALE':
                _set_length(settings, a, 'LENGTH', self.factor, self.factor * float(current[a]))
            else:
                _set_length(settings, a, 'FLIP', -1.0, -float(current[a]))
        kind = "Length x%g" % self.factor if self.mode == 'SCALE' else "Flip"
        return self.done(settings, "%s constraint on arc(s) %s: click Generate Polycube to "
                         "apply" % (kind, ", ".join(map(str, arcs))))


class POLYCUBE_OT_keep_apart(_OnPolycube, bpy.types.Operator):
    """Keep the two selected parallel faces of the polycube on their current sides"""
    bl_idname = "polycube.keep_apart"
    bl_label = "Polycube: Keep Faces Apart"

    def run(self, context):
        obj, pcobj, entry = _polycube_and_entry(self, context)
        settings = obj.polycube
        fids = mesh_io.selected_face_ids(pcobj)
        patch = mesh_io.read_int_attribute(pcobj, "patch", 'FACE')
        ok = patch is not None and len(patch) == len(pcobj.data.polygons)
        patches = sorted(set(int(p) for p in patch[fids])) if ok else []
        if len(patches) != 2:
            raise Failure("Select faces of exactly two patches of '%s' (got %d)" % (
                pcobj.name, len(patches)), settings)
        i, j = patches
        axis = entry["patch_axis"]
        if axis[i] != axis[j]:
            raise Failure("Patches %d and %d are not parallel (%s vs %s)" % (
                i, j, AXIS_NAMES[axis[i]], AXIS_NAMES[axis[j]]), settings)
        off = np.asarray(entry["solution"].offsets_for(state.coefficient_values(settings)))
        if off[i] < off[j]:
            i, j = j, i
        for k in reversed(range(len(settings.constraints))):
            c = settings.constraints[k]
            if c.kind == 'SEPARATION' and {c.patch_a, c.patch_b} == {i, j}:
                settings.constraints.remove(k)
        c = settings.constraints.add()
        c.kind, c.patch_a, c.patch_b, c.lower = 'SEPARATION', i, j, settings.solve.min_length
        return self.done(settings, "Keep apart: patch %d stays at least %g above patch %d "
                         "along %s: click Generate Polycube to apply"
                         % (i, c.lower, j, AXIS_NAMES[axis[i]]))


class POLYCUBE_OT_constraint_clear(PolycubeOperator, bpy.types.Operator):
    """Remove constraints: of the selected polycube edges, one by index, or all"""
    bl_idname = "polycube.constraint_clear"
    bl_label = "Polycube: Clear Constraints"

    index: IntProperty(name="Index", description="Constraint to remove (-1: those of the "
                       "selected edges, -2: all)", default=-1)

    def run(self, context):
        obj = self.source(context)
        settings = obj.polycube
        cons = settings.constraints
        if self.index == -2:
            n = len(cons)
            cons.clear()
        elif self.index >= 0:
            if self.index >= len(cons):
                raise Failure("No constraint #%d" % self.index, settings)
            cons.remove(self.index)
            n = 1
        else:
            pcobj = settings.polycube_object
            if pcobj is None:
                raise Failure("No polycube object: click Generate Polycube", settings)
            arcs = set(_selected_arcs(pcobj))
            if not arcs:
                raise Failure("Select edges of '%s' whose constraints to clear" % pcobj.name,
                              settings)
            n = 0
            for k in reversed(range(len(cons))):
                if cons[k].kind in {'LENGTH', 'FLIP'} and cons[k].arc in arcs:
                    cons.remove(k)
                    n += 1
        settings.active_constraint = min(settings.active_constraint, max(len(cons) - 1, 0))
        return self.done(settings, "Removed %d constraint(s): click Generate Polycube to apply"
                         % n)


_classes = (POLYCUBE_OT_mark_graph, POLYCUBE_OT_clear_graph, POLYCUBE_OT_export_obj,
            POLYCUBE_OT_validate, POLYCUBE_OT_select_problem, POLYCUBE_OT_select_bad_cells,
            POLYCUBE_OT_generate,
            POLYCUBE_OT_reset_sliders, POLYCUBE_OT_make_valid, POLYCUBE_OT_constraint_length,
            POLYCUBE_OT_keep_apart, POLYCUBE_OT_constraint_clear) + mesher_operators.classes


def register():
    for c in _classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
    state.clear_cache()
