# Panels only draw: run their draw() against a recording layout (no window in background
# mode) and check every property, operator and list they reference exists.

import bpy
import pytest

from helpers import from_generator, run


class _OpProps:
    def __init__(self, idname):
        cat, name = idname.split(".")
        self._rna = getattr(getattr(bpy.ops, cat), name).get_rna_type()

    def __setattr__(self, key, value):
        if key != "_rna":
            assert key in self._rna.properties, key
        object.__setattr__(self, key, value)


class Layout:
    """Records what a panel draws; checks references."""

    def __init__(self, log):
        self.log = log
        self.alert = False
        self.enabled = True

    def _sub(self, *a, **k):
        return Layout(self.log)

    row = column = box = split = _sub

    def label(self, text="", icon='NONE', **k):
        self.log.append(("label", text))

    def prop(self, data, prop, **k):
        assert prop in data.bl_rna.properties, prop
        # A stage's settings (Object.polycube.quads, ...) are logged as "quads.cell_size".
        path = data.path_from_id() if isinstance(data, bpy.types.PropertyGroup) else ""
        if path.startswith("polycube.") and "[" not in path:
            prop = path[len("polycube."):] + "." + prop
        self.log.append(("prop", prop))

    def operator(self, idname, text=None, **k):
        self.log.append(("operator", idname))
        if text is not None:
            self.log.append(("button", text))
        return _OpProps(idname)

    def menu(self, idname, **k):
        self.log.append(("menu", idname))

    def separator(self, **k):
        pass

    def template_list(self, listtype, list_id, data, prop, active_data, active_prop, **k):
        assert hasattr(bpy.types, listtype), listtype
        assert prop in data.bl_rna.properties and active_prop in active_data.bl_rna.properties
        self.log.append(("list", prop))
        ul = getattr(bpy.types, listtype)
        for i, item in enumerate(getattr(data, prop)):
            ul.draw_item(None, bpy.context, Layout(self.log), data, item, 0, active_data,
                         active_prop, i)


def drawn(kind, active=None):
    """The texts of what the panels draw of `kind` ("label", "button"), with `active` (when
    given) made the active object first."""
    if active is not None:
        bpy.context.view_layer.objects.active = active
    return [t for k, t in draw_all(bpy.context) if k == kind]


def draw_all(context):
    import polycube_shape_space.panels as panels
    log = []
    for cls in panels._classes:
        if not issubclass(cls, bpy.types.Panel):
            continue
        if hasattr(cls, "poll") and not cls.poll(context):
            continue
        fake = type("P", (), {"layout": Layout(log)})()
        cls.draw(fake, context)
    return log


def test_draw_without_object(fresh):
    log = draw_all(bpy.context)
    assert any("No active object" in t for k, t in log if k == "label")


def test_draw_states(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=91, target_triangles=2000)
    log = draw_all(bpy.context)
    assert ("operator", "polycube.validate") in log
    me = src.data
    k = next(e.index for e in me.edges if e.use_seam)
    me.edges[k].use_seam = False
    run(bpy.ops.polycube.validate)
    log = draw_all(bpy.context)
    assert ("list", "problems") in log
    assert ("operator", "polycube.select_problem") in log
    me.edges[k].use_seam = True
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    log = draw_all(bpy.context)
    assert ("list", "coefficients") in log
    assert sum(1 for k, t in log if k == "prop" and t == "value") == src.polycube.dimension
    assert ("operator", "polycube.keep_apart") in log
    # From the polycube object the panel shows its source.
    bpy.context.view_layer.objects.active = src.polycube.polycube_object
    assert ("list", "coefficients") in draw_all(bpy.context)
    src.polycube.coefficients[0].value = 0.5
    log = draw_all(bpy.context)
    assert ("operator", "polycube.make_valid") in log


def test_draw_proposal_and_polycube_mesh(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=92, target_triangles=1500)
    log = draw_all(bpy.context)
    assert ("operator", "polycube.propose_seams") in log
    for prop in ("proposal.detail", "proposal.replace", "proposal.attempts"):
        assert ("prop", prop) in log
    assert ("operator", "polycube.parameterize") not in log    # no polycube yet
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    log = draw_all(bpy.context)
    assert ("operator", "polycube.parameterize") in log
    assert ("prop", "mesh.object") not in log
    assert run(bpy.ops.polycube.parameterize)[0] == {'FINISHED'}
    for active in (src, src.polycube.mesh.object):
        bpy.context.view_layer.objects.active = active
        log = draw_all(bpy.context)
        assert ("prop", "mesh.object") in log and ("prop", "value") in log
        assert ("label", "Inverted 0   Degenerate 0") in log
    bpy.context.view_layer.objects.active = src
    src.polycube.coefficients[0].value = 0.001
    log = draw_all(bpy.context)
    assert any("Parameterize again" in t for k, t in log if k == "label")


def test_draw_when_native_missing(fresh, monkeypatch):
    import polycube_shape_space.native as native
    monkeypatch.setattr(native, "_module", None)
    monkeypatch.setattr(native, "_error", "native module 'polycube' could not be loaded: x")
    log = draw_all(bpy.context)
    assert ("label", "Solver unavailable") in log


def test_stages_are_collapsible_sub_panels(fresh):
    import polycube_shape_space.panels as panels
    subs = [c for c in panels._classes if issubclass(c, bpy.types.Panel)
            and c.bl_idname != "POLYCUBE_PT_main"]
    assert len(subs) == 8 and all(c.bl_parent_id == "POLYCUBE_PT_main" for c in subs)
    closed = {c.bl_label for c in subs if 'DEFAULT_CLOSED' in getattr(c, "bl_options", ())}
    assert closed == {"Shape Space", "Constraints", "Polycube Mesh", "Quad Mesh", "Hex Mesh"}


def test_buttons_say_what_they_do(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=91, target_triangles=2000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    texts = drawn("button")
    bpy.ops.object.mode_set(mode='EDIT')
    texts += drawn("button")
    bpy.ops.object.mode_set(mode='OBJECT')
    assert "Mark Selected Edges" in texts and "Clear All Graph Edges" in texts
    # Every button names its action and its object; the one-word Select is a problem's row.
    vague = [t for t in texts if len(t.split()) < 2 and t not in ("", "Select")]
    assert not vague, vague


def test_messages_are_wrapped_not_cut(fresh, pc):
    import polycube_shape_space.panels as panels
    src, truth = from_generator(pc, genus=1, seed=91, target_triangles=2000)
    words = ("Polycube '%s': a status line long enough to need several lines in the sidebar, "
             "with a path /a/very/long/path/to/some/file_that_does_not_fit_on_one_line.vtk "
             "at its end" % src.name)
    src.polycube.status = words
    log = draw_all(bpy.context)
    width = panels.wrap_width(bpy.context)
    lines = [t for k, t in log if k == "label"]
    start = next(i for i, t in enumerate(lines) if t.startswith("Polycube '%s'" % src.name))
    shown = []
    for t in lines[start:]:
        assert len(t) <= width, t
        shown.append(t)
        if "".join(shown).replace(" ", "") == words.replace(" ", ""):
            break
    assert "".join(shown).replace(" ", "") == words.replace(" ", "")
    assert len(shown) > 2
    # A problem's message is shown whole below the list, not cut in its row.
    me = src.data
    k = next(e.index for e in me.edges if e.use_seam)
    me.edges[k].use_seam = False
    run(bpy.ops.polycube.validate)
    message = src.polycube.problems[0].message
    labels = drawn("label")
    first = next(i for i, t in enumerate(labels) if t.startswith("1. ") and t != "1. " +
                 src.polycube.problems[0].code)
    joined = " ".join(labels[first:first + 20])
    assert ("1. " + message).split() == joined.split()[:len(("1. " + message).split())]
