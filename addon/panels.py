# The "Polycube" tab of the 3D View sidebar. Panels only draw stored properties.

import textwrap

import bpy

from . import native, state
from .writers import AXIS_NAMES


def _source(context):
    return state.source_of(context.active_object)


class POLYCUBE_UL_problems(bpy.types.UIList):
    """One row per problem: its code (the message in full below the list) and Select."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_prop, index):
        row = layout.row(align=True)
        row.label(text="%d. %s" % (index + 1, item.code), icon='ERROR')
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


def wrap_width(context):
    """Characters that fit on a line of the sidebar (about 7 pixels each at UI scale 1)."""
    region = getattr(context, "region", None)
    width = region.width if region is not None else 300
    prefs = getattr(context, "preferences", None)
    scale = (prefs.system.ui_scale if prefs is not None else 0.0) or 1.0   # 0 without a window
    return max(20, int(width / (7 * scale)))


def wrapped_label(layout, context, text, icon='NONE'):
    """`text` as lines that fit the sidebar (a label is cut off at its width)."""
    col = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, wrap_width(context)) or [""]):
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
    """A sub-panel (a stage, collapsible) shown for a mesh source."""
    bl_parent_id = "POLYCUBE_PT_main"

    @classmethod
    def poll(cls, context):
        return _mesh_source(context) is not None


class _LaterPanel(_MeshPanel):
    """A later stage: closed until the user opens it."""
    bl_options = {'DEFAULT_CLOSED'}


class _GeneratedPanel(_LaterPanel):
    """A later stage shown once the source has a polycube."""

    @classmethod
    def poll(cls, context):
        src = _mesh_source(context)
        return src is not None and src.polycube.polycube_object is not None


def _sizing(layout, g, count):
    """The sizing switch of a mesher's settings `g`, then its cell size or `count` (the other
    choice than 'SIZE'); returns the column to add options to."""
    layout.row().prop(g, "sizing", expand=True)
    col = layout.column(align=True)
    col.prop(g, "cell_size" if g.sizing == 'SIZE' else count)
    return col


def _output_column(layout, g):
    """A column with the output object of the stage settings `g`, or None while it has none."""
    if g.object is None or g.object.type != 'MESH':
        return None
    col = layout.column(align=True)
    col.prop(g, "object", text="Object")
    return col


def _stale_note(layout, context, g, stage):
    if g.stale:
        wrapped_label(layout, context, "The polycube changed: %s again" % stage, icon='INFO')


def _jacobian_labels(col, g, ok):
    col.label(text="Scaled Jacobian %.3f min" % g.min_scaled_jacobian,
              icon='CHECKMARK' if ok else 'ERROR')
    col.label(text="Scaled Jacobian %.3f mean" % g.mean_scaled_jacobian)


def _fit_labels(col, g):
    col.label(text="Hausdorff %.2e (of the diagonal)" % g.hausdorff)
    col.label(text="Cell %.4g   Time %.0f ms" % (g.cell, g.time_ms))


class POLYCUBE_PT_main(_PolycubePanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_main"
    bl_label = "Polycube Shape Space"

    def draw(self, context):
        layout = self.layout
        if native.module() is None:
            box = layout.box()
            box.alert = True
            box.label(text="Solver unavailable", icon='ERROR')
            wrapped_label(box, context, native.error() or "unknown reason")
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
            wrapped_label(layout, context, "Modifiers are ignored: the base mesh is used",
                          icon='MODIFIER')
        layout.prop(s, "placement", text="Outputs")
        if s.status:
            wrapped_label(layout, context, s.status)


class POLYCUBE_PT_graph(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_graph"
    bl_label = "Layout Graph"

    def draw(self, context):
        layout = self.layout
        obj = _source(context)
        s = obj.polycube
        if context.mode == 'EDIT_MESH':
            row = layout.row(align=True)
            row.operator("polycube.mark_graph", text="Mark Selected Edges", icon='EDGESEL')
            row.operator("polycube.clear_graph", text="Clear Selected Edges").selected = True
        else:
            wrapped_label(layout, context, "Mark graph edges in Edit Mode (Edge menu), or "
                          "propose them below", icon='INFO')
        layout.operator("polycube.clear_graph", text="Clear All Graph Edges",
                        icon='X').selected = False
        layout.operator("polycube.validate", text="Validate Graph", icon='CHECKMARK')
        layout.operator("polycube.export_obj", text="Export OBJ with Graph", icon='EXPORT')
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
            if 0 <= s.active_problem < len(s.problems):
                wrapped_label(box, context, "%d. %s" % (
                    s.active_problem + 1, s.problems[s.active_problem].message))
            if s.problems_omitted:
                box.label(text="... and %d more" % s.problems_omitted)


class POLYCUBE_PT_propose(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_propose"
    bl_label = "Propose Seams"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        col = layout.column(align=True)
        col.prop(s.proposal, "detail", slider=True)
        col.prop(s.proposal, "attempts")
        col.prop(s.proposal, "replace")
        layout.operator("polycube.propose_seams", text="Propose Seams", icon='AUTO')
        if any(p.code == "patch_with_handle" for p in s.problems):
            box = layout.box()
            wrapped_label(box, context, "The handles named may be why no layout goes through: "
                          "fill them, then propose again with Replace Seams", icon='INFO')
            col = box.column(align=True)
            col.prop(s.proposal, "fill_max_area")
            col.operator("polycube.fill_small_handles", text="Fill Small Handles",
                         icon='MOD_REMESH')


class POLYCUBE_PT_generate(_MeshPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_generate"
    bl_label = "Polycube"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        col = layout.column(align=True)
        col.prop(s.solve, "energy", text="")
        col.prop(s.solve, "min_length")
        layout.operator("polycube.generate", text="Generate Polycube", icon='MESH_CUBE')
        if s.polycube_object is not None:
            col = layout.column(align=True)
            col.prop(s, "polycube_object", text="Object")
            col.label(text="Energy %.5g   %s" % (s.energy, "valid" if s.valid else "NOT valid"),
                      icon='CHECKMARK' if s.valid else 'ERROR')


class POLYCUBE_PT_shape_space(_LaterPanel, bpy.types.Panel):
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
        row.operator("polycube.reset_sliders", text="Reset Sliders", icon='LOOP_BACK')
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
        wrapped_label(layout, context, "Select edges or faces of the polycube object in "
                      "Edit Mode, then:", icon='INFO')
        row = layout.row(align=True)
        op = row.operator("polycube.constraint_length", text="Scale Edge Length")
        op.mode = 'SCALE'
        op = row.operator("polycube.constraint_length", text="Flip Edge")
        op.mode = 'FLIP'
        layout.operator("polycube.keep_apart", text="Keep Faces Apart", icon='ARROW_LEFTRIGHT')
        layout.operator("polycube.constraint_clear", text="Clear Edge Constraints").index = -1
        if len(s.constraints):
            layout.template_list("POLYCUBE_UL_constraints", "", s, "constraints", s,
                                 "active_constraint", rows=3)
            layout.operator("polycube.constraint_clear", text="Clear All Constraints").index = -2
            wrapped_label(layout, context, "Generate Polycube applies them")


class POLYCUBE_PT_mesh(_GeneratedPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_mesh"
    bl_label = "Polycube Mesh"

    def draw(self, context):
        layout = self.layout
        s = _source(context).polycube
        layout.operator("polycube.parameterize", text="Map Mesh onto Polycube", icon='UV')
        g = s.mesh
        col = _output_column(layout, g)
        if col is None:
            return
        keys = g.object.data.shape_keys
        key = keys.key_blocks.get("Polycube") if keys is not None else None
        if key is not None:
            col.prop(key, "value", text="Source ↔ Polycube", slider=True)
        _stale_note(layout, context, g, "Parameterize")
        ok = g.inverted == 0 and g.degenerate == 0
        col = layout.column(align=True)
        col.label(text="Inverted %d   Degenerate %d" % (g.inverted, g.degenerate),
                  icon='CHECKMARK' if ok else 'ERROR')
        if g.split_vertices:
            col.label(text="%d split vertices (triangulated copy)" % g.split_vertices)
        col.label(text="Dirichlet %.3f mean, %.3f max" % (g.dirichlet_mean, g.dirichlet_max))
        col.label(text="Area ratio %.3f mean, %.3f max" % (g.area_ratio_mean,
                                                           g.area_ratio_max))


def _select_bad(layout, output):
    layout.operator("polycube.select_bad_cells", text="Select Bad Cells",
                    icon='RESTRICT_SELECT_OFF').output = output


class POLYCUBE_PT_quads(_LaterPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_quads"
    bl_label = "Quad Mesh"

    def draw(self, context):
        layout = self.layout
        q = _source(context).polycube.quads
        col = _sizing(layout, q, "target_faces")
        col.prop(q, "level")
        col.prop(q, "scheme", text="")
        col.prop(q, "untangle")
        row = col.row()
        row.active = q.untangle
        row.prop(q, "crease_angle")
        layout.operator("polycube.quad_mesh", text="Make Quad Mesh", icon='MESH_GRID')
        if _output_column(layout, q) is None:
            return
        _stale_note(layout, context, q, "Quad Mesh")
        col = layout.column(align=True)
        col.label(text="Faces %d (%d cells)" % (q.faces, q.coarse_faces))
        col.label(text="Vertices %d   Irregular %d" % (q.vertices, q.irregular))
        _jacobian_labels(col, q, q.min_scaled_jacobian > 0)
        if q.turned_over:
            col.label(text="Turned over %d" % q.turned_over, icon='ERROR')
        if q.folded:
            col.label(text="Folded over the source %d" % q.folded, icon='ERROR')
        if q.crushed:
            col.label(text="Crushed %d" % q.crushed, icon='ERROR')
        if q.folded or q.min_scaled_jacobian <= 0:
            _select_bad(col, 'QUADS')
        _fit_labels(col, q)


class POLYCUBE_PT_hex(_LaterPanel, bpy.types.Panel):
    bl_idname = "POLYCUBE_PT_hex"
    bl_label = "Hex Mesh"

    def draw(self, context):
        layout = self.layout
        h = _source(context).polycube.hex
        _sizing(layout, h, "target_cells").prop(h, "padding")
        layout.prop(h, "filepath")
        layout.operator("polycube.hex_mesh", text="Make Hex Mesh", icon='MESH_CUBE')
        if _output_column(layout, h) is None:
            return
        _stale_note(layout, context, h, "Hex Mesh")
        col = layout.column(align=True)
        col.label(text="Hexes %d   Vertices %d" % (h.hexes, h.vertices))
        _jacobian_labels(col, h, h.inverted == 0)
        col.label(text="Inverted %d" % h.inverted)
        if h.boundary_folded:
            col.label(text="Boundary folded over the source %d" % h.boundary_folded, icon='ERROR')
        if h.crushed:
            col.label(text="Crushed %d" % h.crushed, icon='ERROR')
        if h.inverted or h.boundary_folded:
            _select_bad(col, 'HEX')
        _fit_labels(col, h)
        if h.written:
            wrapped_label(col, context, "Written: %s" % h.written, icon='FILE')


# Object > Polycube, by stage: every operator but Select Problem (a button of each problem),
# so that the menus and F3 find them.
MENU_STAGES = (
    ("propose_seams", "fill_small_handles", "validate", "clear_graph", "export_obj"),
    ("generate", "reset_sliders", "make_valid"),
    ("constraint_length", "keep_apart", "constraint_clear"),
    ("parameterize", "quad_mesh", "hex_mesh", "select_bad_cells"),
)


class POLYCUBE_MT_object(bpy.types.Menu):
    """Object > Polycube: every operator, so that F3 and the menus find them."""
    bl_idname = "POLYCUBE_MT_object"
    bl_label = "Polycube"

    def draw(self, context):
        layout = self.layout
        for i, stage in enumerate(MENU_STAGES):
            if i:
                layout.separator()
            for idname in stage:
                layout.operator("polycube." + idname)


def _object_menu(self, context):
    self.layout.menu(POLYCUBE_MT_object.bl_idname)


def _edge_menu(self, context):
    """Edit Mode > Edge: the graph edges next to Blender's Mark Seam."""
    layout = self.layout
    layout.separator()
    layout.operator("polycube.mark_graph", text="Mark Graph Edges")
    layout.operator("polycube.clear_graph", text="Clear Graph Edges").selected = True


def _import_menu(self, context):
    self.layout.operator("polycube.import_obj", text="Polycube OBJ (with seams) (.obj)")


def _export_menu(self, context):
    self.layout.operator("polycube.export_obj", text="Wavefront with Layout Graph (.obj)")


_classes = (POLYCUBE_MT_object, POLYCUBE_UL_problems, POLYCUBE_UL_coefficients,
            POLYCUBE_UL_constraints, POLYCUBE_PT_main, POLYCUBE_PT_graph, POLYCUBE_PT_propose,
            POLYCUBE_PT_generate, POLYCUBE_PT_shape_space, POLYCUBE_PT_constraints,
            POLYCUBE_PT_mesh, POLYCUBE_PT_quads, POLYCUBE_PT_hex)
# (menu, function) pairs appended on register.
_MENUS = (("VIEW3D_MT_object", _object_menu), ("VIEW3D_MT_edit_mesh_edges", _edge_menu),
          ("TOPBAR_MT_file_import", _import_menu), ("TOPBAR_MT_file_export", _export_menu))


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    for menu, fn in _MENUS:
        getattr(bpy.types, menu).append(fn)


def unregister():
    for menu, fn in reversed(_MENUS):
        getattr(bpy.types, menu).remove(fn)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
