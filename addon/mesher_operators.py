# Operators of the long stages: Parameterize, Quad Mesh, Hex Mesh, Propose Seams (worker thread,
# progress, cancel: operator_base.JobOperator) and Fill Small Handles. Each reads and checks on
# the main thread, yields the native call as a jobs.Work and writes its result when it is back.

import math
import time

import bpy
import numpy as np

from . import hex_io, mesh_io, native, state, writers
from .jobs import Work
from .operator_base import Failure, JobOperator, validate_source

# Codes of the core that are not about the graph itself (the graph may be fine).
_NON_GRAPH_CODES = {"infeasible_constraints", "zero_length_arc", "self_intersection",
                    "invalid_argument"}


def mesher_failure(src, exc, data, what, hint=""):
    """The Failure of a PolycubeError / ValueError of a mesher: problems stored on the source
    (graph errors also mark the graph invalid, for the Layout Graph panel). `hint` is added to
    the message of a failure that is not about the graph."""
    settings = src.polycube
    code = getattr(exc, "code", "")
    if not code:   # ValueError: a bad option, checked before the core runs
        return Failure("Cannot build the %s: %s" % (what, exc), settings)
    state.store_problems(settings, list(getattr(exc, "errors", [])), getattr(exc, "omitted", 0),
                         data)
    if code not in _NON_GRAPH_CODES:
        settings.validated, settings.graph_ok = True, False
        n = len(settings.problems) + settings.problems_omitted
        return Failure("Cannot build the %s: invalid graph, %d problem(s), first: %s [%s]" % (
            what, n, state.message_of(exc), code), settings)
    if code == "infeasible_constraints":
        hint = (" (a cell larger than the shortest polycube edge cannot keep the constraints: "
                "use a smaller cell size or more faces)")
    return Failure("Cannot build the %s: %s [%s]%s" % (what, state.message_of(exc), code, hint),
                   settings)


def size_keywords(g, count, target):
    """The mesher keyword of the sizing of stage settings `g`: size, its cell size, or `count`,
    its property `target`."""
    if g.sizing == 'SIZE':
        return {"size": float(g.cell_size)}
    return {count: int(getattr(g, target))}


def mesher_job(src, data, kwargs, stage, verb, hint="", **options):
    """The core's mesher `stage` ("quad_mesh", "hex_mesh") as the job "<verb> '<source>'": its
    result, or mesher_failure() raised (with `hint`)."""
    pc = native.module()
    try:
        return (yield Work("%s '%s'" % (verb, src.name), lambda progress: state.mesher_call(
            stage, data, kwargs, progress=progress, **options)))
    except (pc.PolycubeError, ValueError) as exc:
        raise mesher_failure(src, exc, data, stage.replace("_", " "), hint)


def publish_mesh(src, res, group, write, figures):
    """The mesher's result `res` as its object (write(src, res), returned), its statistics and
    `figures` stored on Object.polycube and its <group>."""
    out = write(src, res)
    state.mesher_succeeded(src.polycube, res)
    state.store_mesher_figures(getattr(src.polycube, group), res, figures)
    return out


# ---------------------------------------------------------------------------------------------
# The polycube mesh (Parameterize)

class POLYCUBE_OT_parameterize(JobOperator, bpy.types.Operator):
    """Map the mesh bijectively onto its polycube: create or update <source>_polycube_mesh
    with a shape key "Polycube" (0 = source shape, 1 = on the polycube) and a UV map"""
    bl_idname = "polycube.parameterize"
    bl_label = "Polycube: Parameterize"

    @classmethod
    def unavailable_for(cls, src):
        settings = src.polycube
        if settings.polycube_object is None or not settings.state_json:
            return "No polycube yet: click Generate Polycube first"
        if not settings.slider_valid:
            return ("The polycube is not valid (the sliders left the valid region): click "
                    "Make Valid or Reset first")
        return None

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        pcobj = settings.polycube_object
        st = state.load_state(settings)
        if pcobj is None or pcobj.type != 'MESH' or st is None:
            raise Failure("No polycube yet: click Generate Polycube first", settings)
        mobj = settings.mesh.object
        if mobj is not None and mobj.mode == 'EDIT':
            raise Failure("Leave Edit Mode of '%s' before parameterizing" % mobj.name, settings)
        if mesh_io.fingerprint(data) != st.get("fingerprint"):
            raise Failure("Mesh '%s' changed since the last Generate: click Generate Polycube "
                          "first" % obj.name, settings)
        entry, msg = state.get_solution(obj)
        if entry is None:
            raise Failure(msg, settings)
        if not settings.slider_valid:
            raise Failure("Cannot parameterize: the polycube is not valid (the sliders left "
                          "the valid region). Click Make Valid or Reset first", settings)
        pc = native.module()
        c = state.coefficient_values(settings)
        sol = entry["solution"]
        t0 = time.perf_counter()
        try:
            # The core's parameterize has no progress hook: a cancel takes effect once it is done.
            param = yield Work("Parameterizing '%s'" % obj.name, lambda progress: sol.parameterize(
                coefficients=c if len(c) and np.any(c) else None))
        except pc.PolycubeError as exc:
            errors = list(getattr(exc, "errors", [])) or [
                {"code": getattr(exc, "code", "Error"), "message": state.message_of(exc)}]
            state.store_problems(settings, errors, 0, data)
            raise Failure("Cannot parameterize: %s [%s]" % (
                errors[0].get("message", "no result"), errors[0].get("code", "?")), settings)
        ms = (time.perf_counter() - t0) * 1e3
        state.store_figures(settings.mesh, param, state.MESH_FIGURES)
        m = settings.mesh
        if m.inverted or m.degenerate:
            raise Failure("Parameterization is not bijective: %d inverted and %d degenerate "
                          "triangle(s)" % (m.inverted, m.degenerate), settings)
        mobj = writers.write_polycube_mesh(obj, sol, param, data)
        m.stale = False
        settings.problems.clear()
        return self.done(settings, (
            "Polycube mesh '%s': %d vertices (%d split), %d inverted, %d degenerate, "
            "Dirichlet %.3g mean / %.3g max, area ratio %.3g mean / %.3g max (%.0f ms)" % (
                mobj.name, len(mobj.data.vertices), m.split_vertices, m.inverted, m.degenerate,
                m.dirichlet_mean, m.dirichlet_max, m.area_ratio_mean, m.area_ratio_max, ms)),
            warnings)


# ---------------------------------------------------------------------------------------------
# Quad Mesh

def coarse_cell_notes(q, res):
    """Warnings when the cells are too coarse for the polycube: every arc keeps at least one
    cell, so arcs shorter than a cell are stretched, and the quads may fold."""
    sol = res["solution"]
    lengths = np.abs(np.asarray(sol.arc_lengths_for(np.zeros(int(sol.dimension))),
                                dtype=np.float64))
    shortest = float(lengths.min()) if len(lengths) else 0.0
    cell = float(res["size"])
    notes = []
    if q.min_scaled_jacobian <= 0:
        notes.append("some quads are folded (min scaled Jacobian %.3f)" % q.min_scaled_jacobian)
    if q.turned_over:
        notes.append("%d quad(s) face away from the surface" % q.turned_over)
    if q.folded:
        notes.append("%d quad(s) fold over the surface (a corner against the source triangle "
                     "under it)" % q.folded)
    if res["onto_solution"]:
        notes.append("the map onto the rounded polycube folded, so the quads went through the "
                     "polycube's own map")
    if shortest > 0 and cell > shortest:
        notes.append("the cell (%.4g) is longer than the shortest polycube edge (%.4g), which "
                     "was stretched to one cell" % (cell, shortest))
    if notes:
        notes[-1] += ": use a smaller cell size or more faces"
    return notes


class POLYCUBE_OT_quad_mesh(JobOperator, bpy.types.Operator):
    """Quad mesh of the source through its polycube (unit cells refined with OpenSubdiv and
    pulled back onto the surface): create or update <source>_quads"""
    bl_idname = "polycube.quad_mesh"
    bl_label = "Polycube: Quad Mesh"

    def run(self, context):
        obj, data, kwargs, warnings = self.mesher_data(context, "quads", "quad meshing")
        q = obj.polycube.quads
        # Sizes that would take all memory are the core's to refuse (QuadMeshOptions::max_faces,
        # IntegerPolycubeOptions::max_cells): its message is the report.
        kwargs.update(size_keywords(q, "faces", "target_faces"))
        res = yield from mesher_job(obj, data, kwargs, "quad_mesh", "Quad meshing",
                                    level=int(q.level), scheme=q.scheme,
                                    untangle=bool(q.untangle),
                                    creases=math.degrees(q.crease_angle))
        qobj = publish_mesh(obj, res, "quads", writers.write_quad_object, state.QUAD_FIGURES)
        return self.done(obj.polycube, (
            "Quad mesh '%s': %d quads (%d cells, level %d), %d irregular vertices, scaled "
            "Jacobian %.3f min / %.3f mean, Hausdorff %.3g (%.0f ms)" % (
                qobj.name, q.faces, q.coarse_faces, q.level, q.irregular,
                q.min_scaled_jacobian, q.mean_scaled_jacobian, q.hausdorff, q.time_ms)),
            list(warnings) + coarse_cell_notes(q, res))


# ---------------------------------------------------------------------------------------------
# Hex Mesh

class POLYCUBE_OT_hex_mesh(JobOperator, bpy.types.Operator):
    """All-hex mesh of the source's interior through its polycube (unit cells, padding layer,
    volume map): create or update <source>_hex, coloured by scaled Jacobian, and write the
    file when a path is set"""
    bl_idname = "polycube.hex_mesh"
    bl_label = "Polycube: Hex Mesh"

    def run(self, context):
        obj, data, kwargs, warnings = self.mesher_data(context, "hex", "hex meshing")
        settings = obj.polycube
        h = settings.hex
        path = bpy.path.abspath(h.filepath) if h.filepath.strip() else ""
        if path:
            problem = hex_io.path_problem(path)
            if problem:
                raise Failure("Cannot write the hex mesh: %s" % problem, settings)
        # Grids too large are the core's to refuse (HexMeshOptions::max_hexes): its message is
        # the report.
        kwargs.update(size_keywords(h, "cells", "target_cells"))
        res = yield from mesher_job(obj, data, kwargs, "hex_mesh", "Hex meshing",
                                    " (try another cell size or cell count)",
                                    padding=bool(h.padding))
        if path:
            try:
                native.module().write_hex_mesh(path, np.asarray(res["V"], dtype=np.float64),
                                               np.asarray(res["H"], dtype=np.int32))
            except (OSError, ValueError, RuntimeError) as exc:
                raise Failure("Cannot write the hex mesh to '%s': %s" % (path, exc), settings)
        hobj = publish_mesh(obj, res, "hex", writers.write_hex_object, state.HEX_FIGURES)
        h.written = path
        notes = list(warnings)
        if h.inverted:
            # Not simply "more cells": on an input coarser than the cells, finer cells fold more
            # (cow, before the floors on edge lengths: 17 inverted at 2,000 cells, 32 at 4,000,
            # 92 at 8,000; its triangles split in four, 120 at 4,000).
            notes.append("%d hexes are inverted (min scaled Jacobian %.3f): try another cell "
                         "size; where the input's triangles are larger than the cells, fewer "
                         "cells" % (h.inverted, h.min_scaled_jacobian))
        if h.boundary_folded:
            notes.append("%d boundary quad(s) fold over the surface" % h.boundary_folded)
        if h.crushed:
            notes.append("%d hexes are crushed (shortest edge under 1%% of the median hex's)"
                         % h.crushed)
        return self.done(settings, (
            "Hex mesh '%s': %d hexes, %d vertices, scaled Jacobian %.3f min / %.3f mean, "
            "%d inverted, Hausdorff %.3g (%.0f ms)%s" % (
                hobj.name, h.hexes, h.vertices, h.min_scaled_jacobian, h.mean_scaled_jacobian,
                h.inverted, h.hausdorff, h.time_ms,
                (", written to '%s'" % path) if path else "")), notes)


# ---------------------------------------------------------------------------------------------
# Automatic layout graph (Propose Seams)

class POLYCUBE_OT_fill_small_handles(JobOperator, bpy.types.Operator):
    """Cut the handles within balls below Max Area of the surface (those Propose Seams names)
    and cap both sides. Changes the mesh: vertices are renumbered, UV maps and attributes
    dropped, seams kept where their edges remain (Ctrl+Z restores it)"""
    bl_idname = "polycube.fill_small_handles"
    bl_label = "Polycube: Fill Small Handles"

    @classmethod
    def unavailable_for(cls, src):
        if src.mode == 'EDIT':
            return "Leave Edit Mode of '%s' before filling its handles" % src.name
        return None

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        if obj.mode == 'EDIT':
            raise Failure("Leave Edit Mode of '%s' before filling its handles" % obj.name,
                          settings)
        if data["num_polygons"] != len(data["F"]):
            raise Failure("'%s' has polygons that are no triangles: triangulate it (Face > "
                          "Triangulate Faces) first; mesh unchanged" % obj.name, settings)
        max_area = float(settings.proposal.fill_max_area)
        pc = native.module()
        res = yield Work("Filling small handles of '%s'" % obj.name,
                         lambda progress: pc.fill_small_handles(
                             data["V"], data["F"], max_area=max_area, seams=data["seams"],
                             progress=progress))
        if res["errors"]:
            state.store_problems(settings, list(res["errors"]), 0, data)
            raise Failure("Cannot fill handles: %s; mesh unchanged"
                          % res["errors"][0]["message"], settings)
        if res["filled"] == 0:
            raise Failure("'%s' has no handle within %.3g of its area; mesh unchanged"
                          % (obj.name, max_area), settings)
        mesh_io.build_polygon_mesh(obj.data, res["V"], list(res["F"]), flat=False)
        ids = mesh_io.edge_ids_of_pairs(mesh_io.edge_pairs(obj.data), res["seams"])
        mesh_io.set_seams(obj, ids[ids >= 0], True)
        settings.problems.clear()
        settings.validated = False
        return self.done(settings, "Filled %d small handle(s) of '%s': the genus drops by as "
                         "many; propose seams again" % (int(res["filled"]), obj.name), warnings)


class POLYCUBE_OT_propose_seams(JobOperator, bpy.types.Operator):
    """Propose a layout graph automatically and mark it as seams, then validate it. Seams
    already marked are kept and built around unless "Replace Seams" is on"""
    bl_idname = "polycube.propose_seams"
    bl_label = "Polycube: Propose Seams"

    def run(self, context):
        obj, data, warnings = self.source_data(context)
        settings = obj.polycube
        prop = settings.proposal
        replace = bool(prop.replace)
        existing = data["seams"]
        locked = None if replace or len(existing) == 0 else existing
        pc = native.module()
        t0 = time.perf_counter()
        try:
            res = yield Work("Proposing seams for '%s'" % obj.name, lambda progress: pc.propose(
                data["V"], data["F"], locked_seams=locked, detail=float(prop.detail),
                attempts=int(prop.attempts), progress=progress))
        except (pc.PolycubeError, ValueError) as exc:
            state.store_problems(settings, list(getattr(exc, "errors", [])),
                                 getattr(exc, "omitted", 0), data)
            raise Failure("Cannot propose seams: %s" % state.message_of(exc), settings)
        ms = (time.perf_counter() - t0) * 1e3
        if float(res["fill_area"]) > 0:  # the handles it names, for Fill Small Handles
            prop.fill_max_area = float(res["fill_area"])
        if not res["valid"]:
            errors = list(res["errors"] or [])
            state.store_problems(settings, errors, 0, data)
            settings.validated, settings.graph_ok = True, False
            raise Failure("No valid layout graph found%s; seams left unchanged%s" % (
                ": " + str(errors[0].get("message", "")) if errors else "",
                " (the proposal kept the %d marked; Replace Seams discards them)"
                % len(existing) if locked is not None else ""), settings)
        pairs = np.asarray(res["seams"], dtype=np.int64).reshape(-1, 2)
        source_name = obj.name
        if data["num_polygons"] != len(data["F"]):
            # Seams may run along diagonals of the polygons: they go onto a triangulated copy
            # (Blender's own triangles, the ones proposed on); the user's mesh stays as it is.
            obj = writers.triangulated_copy(obj, data)
            settings = obj.polycube
            settings.proposal.fill_max_area = prop.fill_max_area
            data, warnings, problem = state.read_source_checked(obj)
            context.view_layer.objects.active = obj
        ids = mesh_io.edge_ids_of_pairs(data["edges"], pairs)
        kept = len(existing) if locked is not None else 0
        if replace:
            mesh_io.set_seams(obj, None, False)
        before = set(int(e) for e in data["seam_edges"]) if not replace else set()
        mesh_io.set_seams(obj, ids, True)
        added = len(set(int(e) for e in ids) - before)
        attempts = int(res["attempts"])
        prefix = ("Proposed %d graph edge(s) (%s), %d charts, %d corners, detail %.2f%s "
                  "(%.0f ms). " % (
                      len(ids), ("%d kept, %d added" % (kept, added)) if locked is not None
                      else ("replacing %d" % len(existing)) if len(existing) else "new",
                      int(res["charts"]), int(res["corners"]), float(res["detail"]),
                      ", %d attempts" % attempts if attempts > 1 else "", ms))
        handles = []  # of a valid layout that does not go through: the handles that may be why
        if not res["maps"]:
            problems = list(res["embedding_errors"] or []) + list(res["map_errors"] or [])
            handles = [e for e in problems if e.get("code") == "patch_with_handle"]
            warning = "The layout %s%s; edit the seams or try another detail." % (
                "embeds but its map folds" if res["embeds"]
                else "does not embed as a valid polycube",
                " (" + str(problems[0].get("message", "")) + ")" if problems else "")
            self.report({'WARNING'}, warning)
            prefix += warning + " "
        if obj.name != source_name:
            prefix += ("'%s' has polygons that are no triangles: the seams are on its "
                       "triangulated copy '%s', in its place ('%s' is hidden, unchanged). "
                       % (source_name, obj.name, source_name))
        data, warnings, problem = state.read_source_checked(obj)
        if problem:
            raise Failure(problem, settings)
        result = validate_source(self, obj, data, warnings, prefix=prefix)
        if handles and settings.graph_ok:  # listed for Select and Fill Small Handles
            state.store_problems(settings, handles, 0, data)
        return result


class POLYCUBE_OT_import_obj(bpy.types.Operator):
    """Import a Wavefront OBJ with its seam graph: the 'l' elements (which File > Import >
    Wavefront drops) become seams of the new mesh object"""
    bl_idname = "polycube.import_obj"
    bl_label = "Polycube OBJ (with seams)"
    bl_options = {'REGISTER', 'UNDO'}

    filepath: bpy.props.StringProperty(subtype='FILE_PATH')
    filter_glob: bpy.props.StringProperty(default="*.obj", options={'HIDDEN'})

    @classmethod
    def poll(cls, context):
        if native.module() is None:
            cls.poll_message_set(native.error() or "native module 'polycube' is not loaded")
            return False
        return True

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        pc = native.module()
        if context.object is not None and context.object.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')   # as Blender's importers do
        try:
            m = pc.read_mesh(bpy.path.abspath(self.filepath))
        except (pc.PolycubeError, ValueError) as exc:
            self.report({'ERROR'}, "Cannot import '%s': %s" % (self.filepath,
                                                                state.message_of(exc)))
            return {'CANCELLED'}
        name = bpy.path.display_name_from_filepath(self.filepath)
        obj = writers.mesh_object(context.collection, name, m["V"], m["F"], m["seams"])
        for other in context.view_layer.objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        obj.polycube.status = "Imported '%s': %d vertices, %d triangles, %d seam edges" % (
            self.filepath, len(m["V"]), len(m["F"]), len(m["seams"]))
        self.report({'INFO'}, obj.polycube.status)
        return {'FINISHED'}


classes = (POLYCUBE_OT_import_obj, POLYCUBE_OT_parameterize, POLYCUBE_OT_fill_small_handles,
           POLYCUBE_OT_propose_seams, POLYCUBE_OT_quad_mesh, POLYCUBE_OT_hex_mesh)
