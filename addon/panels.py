# The "Polycube" tab of the 3D View sidebar. Panels only draw stored properties.

import textwrap

import bpy

from . import native, state
from .writers import AXIS_NAMES


def _source(context):
    return state.source_of(context.active_object)


class POLYCUBE_UL_problems(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_prop, index):
        row = layout.row(align=True)
        row.label(text="%s: %s" % (item.code, item.message), icon='ERROR')
        row.operator("polycube.select_problem", text="Select",
                     icon='RESTRICT_SELECT_OFF').index = index


class POLYCUBE_UL_coefficients(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_prop, index):
        axis = AXIS_NAMES[item.axis] if 0 <= item.axis < 3 else "?"
        layout.prop(item, "value", text="e%d: patch %d (%s)" % (index, item.patch, axis),
                    slider=True)


class POLYCUBE_UL_constraints(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_prop, index):
        row = layout.row(align=True)
        if item.kind == 'LENGTH':
            text = "Arc %d: length x%g = %.4g" % (item.arc, item.factor, item.length)
        elif item.kind == 'FLIP':
            text = "Arc %d: flipped, length %.4g" % (item.arc, item.length)
        else:
            text = "Patch %d above patch %d by >= %g" % (item.patch_a, item.patch_b, item.lower)
        row.label(text=text)
        row.operator("polycube.constraint_clear", text="", icon='X').index = index


def wrapped_label(layout, context, text, icon='NONE'):
    """`text` as lines that fit the sidebar (a label is cut off at its width)."""
    region = getattr(context, "region", None)
    width = max(20, int((region.width if region is not None else 300) / 7))
    col = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, width) or [""]):
        col.label(text=line, icon=icon if i == 0 else 'NONE')


class _PolycubePanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Polycube"


def _mesh_source(context):
    """The source mesh of the active object (itself, or the mesh its polycube came from)."""
    obj = _source(context)
    return obj if obj is not None and obj.type == 'MESH' else None


class _MeshPanel(_PolycubePanel):
    """A sub-panel shown for a mesh source."""
    bl_parent_id = "POLYCUBE_PT_main"

    @classmethod
    def poll(cls, context):
        return _mesh_source(context) is not None


class _GeneratedPanel(_PolycubePanel):
    """A sub-panel shown once the source has a polycube."""
    bl_parent_id = "POLYCUBE_PT_main"

    @classmethod
    def poll(cls, context):
        src = _mesh_source(context)
        return src is not None and src.polycube.polycube_object is not None


class POLYCUBE_PT_main(_PolycubePanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_main"
    bl_label = "Polycube Shape Space"

    def draw(self, context):
        layout = self.layout
        if native.module() is None:
            box = layout.box()
            box.alert = True
            box.label(text="Solver unavailable", icon='ERROR')
            for line in (native.error() or "unknown reason").split(": ", 1):
                box.label(text=line)
        obj = _source(context)
        if obj is None:
            layout.label(text="No active object: select a mesh", icon='INFO')
            return
        if obj.type != 'MESH':
            layout.label(text="'%s' is not a mesh" % obj.name, icon='INFO')
            return
        s = obj.polycube
        layout.label(text=obj.name, icon='MESH_DATA')
        if len(obj.modifiers):
            layout.label(text="Modifiers are ignored (base mesh)", icon='MODIFIER')
        if s.status:
            wrapped_label(layout, context, s.status)


class POLYCUBE_PT_graph(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_graph"
    bl_label = "Layout Graph"

    def draw(self, context):
        layout = self.layout
        obj = _source(context)
        s = obj.polycube
        row = layout.row(align=True)
        if context.mode == 'EDIT_MESH':
            row.operator("polycube.mark_graph", text="Mark", icon='EDGESEL')
        row.operator("polycube.clear_graph", text="Clear", icon='X')
        box = layout.box()
        col = box.column(align=True)
        col.prop(s.proposal, "detail", slider=True)
        col.prop(s.proposal, "attempts")
        col.prop(s.proposal, "replace")
        box.operator("polycube.propose_seams", text="Propose Seams", icon='AUTO')
        if any(p.code == "patch_with_handle" for p in s.problems):
            col = box.column(align=True)
            col.prop(s.proposal, "fill_max_area")
            col.operator("polycube.fill_small_handles", text="Fill Small Handles",
                         icon='MOD_REMESH')
        layout.operator("polycube.validate", text="Validate", icon='CHECKMARK')
        if not s.validated:
            layout.label(text="Not validated yet")
            return
        if s.graph_ok:
            col = layout.column(align=True)
            col.label(text="Nodes %d   Arcs %d   Patches %d" % (s.nodes, s.arcs, s.patches))
            col.label(text="Genus %d   Inner loops %d" % (s.genus, s.inner_loops))
            col.label(text="Shape space dimension %d" % s.dimension)
        if len(s.problems):
            box = layout.box()
            box.alert = True
            n = len(s.problems) + s.problems_omitted
            box.label(text="%d problem(s)" % n, icon='ERROR')
            box.template_list("POLYCUBE_UL_problems", "", s, "problems", s, "active_problem",
                              rows=min(max(len(s.problems), 2), 8))
            if s.problems_omitted:
                box.label(text="... and %d more" % s.problems_omitted)


class POLYCUBE_PT_generate(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_generate"
    bl_label = "Polycube"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        col = layout.column(align=True)
        col.prop(s.solve, "energy", text="")
        col.prop(s.solve, "min_length")
        layout.operator("polycube.generate", icon='MESH_CUBE')
        if s.polycube_object is not None:
            col = layout.column(align=True)
            col.prop(s, "polycube_object", text="Object")
            col.label(text="Energy %.5g   %s" % (s.energy, "valid" if s.valid else "NOT valid"),
                      icon='CHECKMARK' if s.valid else 'ERROR')


class POLYCUBE_PT_shape_space(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_shape_space"
    bl_label = "Shape Space"

    @classmethod
    def poll(cls, context):
        src = _mesh_source(context)
        return src is not None and len(src.polycube.coefficients) > 0

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        layout.label(text="%d basis vectors (0 = optimal fit)" % len(s.coefficients))
        layout.template_list("POLYCUBE_UL_coefficients", "", s, "coefficients", s,
                             "active_coefficient", rows=6)
        row = layout.row(align=True)
        row.operator("polycube.reset_sliders", text="Reset", icon='LOOP_BACK')
        sub = row.row(align=True)
        sub.enabled = not s.slider_valid
        sub.operator("polycube.make_valid", text="Make Valid", icon='CHECKMARK')
        if s.slider_message:
            box = layout.box()
            box.alert = not s.slider_valid
            wrapped_label(box, context, s.slider_message,
                          icon='ERROR' if not s.slider_valid else 'INFO')


class POLYCUBE_PT_constraints(_GeneratedPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_constraints"
    bl_label = "Constraints"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        layout.label(text="Select edges / faces of the polycube object:")
        row = layout.row(align=True)
        op = row.operator("polycube.constraint_length", text="Scale Length")
        op.mode = 'SCALE'
        op = row.operator("polycube.constraint_length", text="Flip")
        op.mode = 'FLIP'
        row.operator("polycube.constraint_clear", text="Clear").index = -1
        layout.operator("polycube.keep_apart", text="Keep Apart", icon='ARROW_LEFTRIGHT')
        if len(s.constraints):
            layout.template_list("POLYCUBE_UL_constraints", "", s, "constraints", s,
                                 "active_constraint", rows=3)
            layout.operator("polycube.constraint_clear", text="Clear All").index = -2


class POLYCUBE_PT_mesh(_GeneratedPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_mesh"
    bl_label = "Polycube Mesh"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        layout.operator("polycube.parameterize", text="Parameterize", icon='UV')
        g = s.mesh
        m = g.object
        if m is None or m.type != 'MESH':
            return
        col = layout.column(align=True)
        col.prop(g, "object", text="Object")
        keys = m.data.shape_keys
        key = keys.key_blocks.get("Polycube") if keys is not None else None
        if key is not None:
            col.prop(key, "value", text="Source ↔ Polycube", slider=True)
        if g.stale:
            layout.label(text="The polycube changed: Parameterize again", icon='INFO')
        ok = g.inverted == 0 and g.degenerate == 0
        col = layout.column(align=True)
        col.label(text="Inverted %d   Degenerate %d" % (g.inverted, g.degenerate),
                  icon='CHECKMARK' if ok else 'ERROR')
        if g.split_vertices:
            col.label(text="%d split vertices (triangulated copy)" % g.split_vertices)
        col.label(text="Dirichlet %.3f mean, %.3f max" % (g.dirichlet_mean, g.dirichlet_max))
        col.label(text="Area ratio %.3f mean, %.3f max" % (g.area_ratio_mean,
                                                           g.area_ratio_max))


class POLYCUBE_PT_quads(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_quads"
    bl_label = "Quad Mesh"

    def draw(self, context):
        layout = self.layout
        q = _source(context).polycube.quads
        layout.row().prop(q, "sizing", expand=True)
        col = layout.column(align=True)
        col.prop(q, "target_faces" if q.sizing == 'FACES' else "cell_size")
        col.prop(q, "level")
        col.prop(q, "scheme", text="")
        col.prop(q, "untangle")
        layout.operator("polycube.quad_mesh", text="Quad Mesh", icon='MESH_GRID')
        if q.object is None or q.object.type != 'MESH':
            return
        col = layout.column(align=True)
        col.prop(q, "object", text="Object")
        if q.stale:
            layout.label(text="The polycube changed: Quad Mesh again", icon='INFO')
        col = layout.column(align=True)
        col.label(text="Faces %d (%d cells)" % (q.faces, q.coarse_faces))
        col.label(text="Vertices %d   Irregular %d" % (q.vertices, q.irregular))
        col.label(text="Scaled Jacobian %.3f min" % q.min_scaled_jacobian,
                  icon='CHECKMARK' if q.min_scaled_jacobian > 0 else 'ERROR')
        col.label(text="Scaled Jacobian %.3f mean" % q.mean_scaled_jacobian)
        if q.turned_over:
            col.label(text="Turned over %d" % q.turned_over, icon='ERROR')
        col.label(text="Hausdorff %.2e (of the diagonal)" % q.hausdorff)
        col.label(text="Cell %.4g   Time %.0f ms" % (q.cell, q.time_ms))


class POLYCUBE_PT_hex(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_hex"
    bl_label = "Hex Mesh"

    def draw(self, context):
        layout = self.layout
        h = _source(context).polycube.hex
        layout.row().prop(h, "sizing", expand=True)
        col = layout.column(align=True)
        col.prop(h, "target_cells" if h.sizing == 'CELLS' else "cell_size")
        col.prop(h, "padding")
        layout.prop(h, "filepath")
        layout.operator("polycube.hex_mesh", text="Hex Mesh", icon='MESH_CUBE')
        if h.object is None or h.object.type != 'MESH':
            return
        col = layout.column(align=True)
        col.prop(h, "object", text="Object")
        if h.stale:
            layout.label(text="The polycube changed: Hex Mesh again", icon='INFO')
        col = layout.column(align=True)
        col.label(text="Hexes %d   Vertices %d" % (h.hexes, h.vertices))
        col.label(text="Scaled Jacobian %.3f min" % h.min_scaled_jacobian,
                  icon='CHECKMARK' if h.inverted == 0 else 'ERROR')
        col.label(text="Scaled Jacobian %.3f mean" % h.mean_scaled_jacobian)
        col.label(text="Inverted %d" % h.inverted)
        col.label(text="Hausdorff %.2e (of the diagonal)" % h.hausdorff)
        col.label(text="Cell %.4g   Time %.0f ms" % (h.cell, h.time_ms))
        if h.written:
            col.label(text="Written: %s" % h.written, icon='FILE')


class POLYCUBE_MT_object(bpy.types.Menu):
    """Object > Polycube: every operator, so that F3 and the menus find them."""
    bl_idname = "POLYCUBE_MT_object"
    bl_label = "Polycube"

    def draw(self, context):
        layout = self.layout
        for idname in ("propose_seams", "validate", "clear_graph", "generate", "reset_sliders",
                       "make_valid", "parameterize", "quad_mesh", "hex_mesh",
                       "fill_small_handles"):
            layout.operator("polycube." + idname)


def _object_menu(self, context):
    self.layout.menu(POLYCUBE_MT_object.bl_idname)


def _import_menu(self, context):
    self.layout.operator("polycube.import_obj", text="Polycube OBJ (with seams) (.obj)")


_classes = (POLYCUBE_MT_object, POLYCUBE_UL_problems, POLYCUBE_UL_coefficients, POLYCUBE_UL_constraints,
            POLYCUBE_PT_main, POLYCUBE_PT_graph, POLYCUBE_PT_generate, POLYCUBE_PT_shape_space,
            POLYCUBE_PT_constraints, POLYCUBE_PT_mesh, POLYCUBE_PT_quads, POLYCUBE_PT_hex)


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(_object_menu)
    bpy.types.TOPBAR_MT_file_import.append(_import_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_import_menu)
    bpy.types.VIEW3D_MT_object.remove(_object_menu)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
