# Every operator of bpy.ops.polycube in every wrong context a user can put it in: a report
# (an error the user reads) or a greyed-out poll saying why, never a Python exception, a
# traceback or "Internal error". Operators that can run there (Generate in Edit Mode, the
# meshers making their outputs again) run.

import bpy
import numpy as np
import pytest

from conftest import enable_addon
from helpers import from_generator, mesh_object


def _cube_obj(tmp):
    """A small OBJ to import: a cube with its 12 edges as `l` seams."""
    path = tmp / "cube.obj"
    if not path.exists():
        corners = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
                 (1, 5, 7, 3)]
        with open(path, "w") as f:
            f.writelines("v %d %d %d\n" % c for c in corners)
            f.writelines("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in quads)
            f.writelines("l %d %d\n" % (a + 1, b + 1) for a in range(8) for b in range(a)
                         if sum(u != v for u, v in zip(corners[a], corners[b])) == 1)
    return str(path)


# What calls need besides the context (a file to read or write, a problem to select).
ARGUMENTS = {"import_obj": lambda tmp: {"filepath": _cube_obj(tmp)},
             "export_obj": lambda tmp: {"filepath": str(tmp / "out.obj")},
             "select_problem": lambda tmp: {"index": 0}}
# The operators that run the solver at length where they can run.
LONG = {"parameterize", "quad_mesh", "hex_mesh", "propose_seams", "fill_small_handles"}


def operator_names():
    import polycube_shape_space.operators as ops
    return sorted(cls.bl_idname.split(".", 1)[1] for cls in ops._classes)


def _small_source(pc):
    src, truth = from_generator(pc, genus=1, seed=5, target_triangles=800)
    s = src.polycube
    s.hex.cell_size, s.quads.cell_size, s.proposal.attempts = 0.1, 0.06, 1
    return src


def no_active_object(pc, tmp):
    _small_source(pc)
    bpy.context.view_layer.objects.active = None


def empty_object(pc, tmp):
    empty = bpy.data.objects.new("Empty", None)
    bpy.context.scene.collection.objects.link(empty)
    bpy.context.view_layer.objects.active = empty


def curve_object(pc, tmp):
    curve = bpy.data.objects.new("Curve", bpy.data.curves.new("Curve", 'CURVE'))
    bpy.context.scene.collection.objects.link(curve)
    bpy.context.view_layer.objects.active = curve


def empty_mesh(pc, tmp):
    mesh_object("empty", np.zeros((0, 3)), np.zeros((0, 3), dtype=int))


def mesh_without_seams(pc, tmp):
    src = _small_source(pc)
    src.data.edges.foreach_set("use_seam", np.zeros(len(src.data.edges), dtype=bool))


def source_in_edit_mode(pc, tmp):
    _small_source(pc)
    assert bpy.ops.polycube.generate() == {'FINISHED'}
    bpy.ops.object.mode_set(mode='EDIT')


def polycube_in_edit_mode(pc, tmp):
    src = _small_source(pc)
    assert bpy.ops.polycube.generate() == {'FINISHED'}
    bpy.context.view_layer.objects.active = src.polycube.polycube_object
    bpy.ops.object.mode_set(mode='EDIT')


def _with_outputs(pc, tmp):
    """The source with its four outputs, made once per test module and reopened."""
    path = tmp.parent / "outputs.blend"
    if not path.exists():
        src = _small_source(pc)
        for op in ("generate", "parameterize", "quad_mesh", "hex_mesh"):
            assert getattr(bpy.ops.polycube, op)() == {'FINISHED'}, src.polycube.status
        bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    enable_addon()
    src = bpy.data.objects["shape"]
    bpy.context.view_layer.objects.active = src
    return src


def outputs_deleted(pc, tmp):
    s = _with_outputs(pc, tmp).polycube
    for obj in (s.polycube_object, s.mesh.object, s.quads.object, s.hex.object):
        bpy.data.objects.remove(obj)


def outputs_collection_deleted(pc, tmp):
    s = _with_outputs(pc, tmp).polycube
    bpy.data.collections.remove(s.polycube_object.users_collection[0])


def output_active_after_its_source_is_deleted(pc, tmp):
    s = _with_outputs(pc, tmp).polycube
    quads = s.quads.object
    bpy.data.objects.remove(bpy.data.objects["shape"])
    bpy.context.view_layer.objects.active = quads


CONTEXTS = [no_active_object, empty_object, curve_object, empty_mesh, mesh_without_seams,
            source_in_edit_mode, polycube_in_edit_mode, outputs_deleted,
            outputs_collection_deleted, output_active_after_its_source_is_deleted]
SLOW_CONTEXTS = {source_in_edit_mode, polycube_in_edit_mode, outputs_deleted,
                 outputs_collection_deleted}


def cases():
    for context in CONTEXTS:
        for name in operator_names():
            marks = [pytest.mark.slow] if context in SLOW_CONTEXTS and name in LONG else []
            yield pytest.param(context, name, marks=marks, id="%s-%s" % (context.__name__, name))


def test_every_operator_is_in_the_table():
    assert set(operator_names()) == {n for n in dir(bpy.ops.polycube) if not n.startswith("_")}


@pytest.mark.parametrize("context, name", list(cases()))
def test_operator_in_a_wrong_context(fresh, pc, tmp_path_factory, capfd, context, name):
    tmp = tmp_path_factory.getbasetemp() / "contexts"
    tmp.mkdir(exist_ok=True)
    context(pc, tmp / "case")
    capfd.readouterr()
    op = getattr(bpy.ops.polycube, name)
    kw = ARGUMENTS.get(name, lambda t: {})(tmp)
    try:
        result, message = op(**kw), ""
    except RuntimeError as exc:            # an error report, or poll() saying why
        result, message = None, str(exc)
    err = capfd.readouterr().err
    assert "Traceback" not in message and "Traceback" not in err, message + err
    assert "Internal error" not in message, message
    assert result == {'FINISHED'} or (result is None and len(message) > 20), (result, message)
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
