# Every failure mode of item 7 gives a clear message: no traceback, no crash.

import os
import subprocess
import sys
import textwrap

import bpy
import numpy as np
import pytest

from conftest import BUILD_DIR, ROOT
from helpers import finished, from_generator, mesh_object, run

OPERATORS = ["validate", "generate", "mark_graph", "clear_graph", "reset_sliders",
             "make_valid", "keep_apart", "constraint_length", "constraint_clear",
             "parameterize", "propose_seams", "quad_mesh", "hex_mesh"]


@pytest.mark.parametrize("name", OPERATORS)
def test_no_active_object(fresh, name):
    bpy.context.view_layer.objects.active = None
    res, msg = run(getattr(bpy.ops.polycube, name))
    assert res == {'CANCELLED'} and "No active object" in msg


@pytest.mark.parametrize("name", OPERATORS)
def test_wrong_object_type(fresh, name):
    empty = bpy.data.objects.new("Empty", None)
    bpy.context.scene.collection.objects.link(empty)
    bpy.context.view_layer.objects.active = empty
    res, msg = run(getattr(bpy.ops.polycube, name))
    assert res == {'CANCELLED'} and "not a mesh" in msg


@pytest.mark.parametrize("name", ["validate", "generate", "propose_seams", "quad_mesh",
                                  "hex_mesh"])
def test_empty_mesh(fresh, pc, name):
    mesh_object("empty", np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    res, msg = run(getattr(bpy.ops.polycube, name))
    assert res == {'CANCELLED'} and "empty" in msg


@pytest.mark.parametrize("name", ["reset_sliders", "make_valid", "keep_apart",
                                  "constraint_length", "parameterize"])
def test_shape_space_operators_before_generate(fresh, pc, name):
    from_generator(pc, genus=0, seed=1, target_triangles=1500)
    res, msg = run(getattr(bpy.ops.polycube, name))
    assert res == {'CANCELLED'} and ("Generate" in msg)


def test_modifiers_use_the_base_mesh(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=81, target_triangles=2000)
    src.modifiers.new("Subdivision", 'SUBSURF')
    finished(bpy.ops.polycube.validate)
    assert "modifier" in src.polycube.status and "base mesh" in src.polycube.status
    assert src.polycube.patches == truth["patches"]
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert "base mesh" in src.polycube.status
    assert src.polycube.nodes == truth["nodes"]


def test_edit_mode_validate_and_generate(fresh, pc):
    import bmesh
    src, truth = from_generator(pc, genus=1, seed=82, target_triangles=2000)
    bpy.ops.object.mode_set(mode='EDIT')
    assert run(bpy.ops.polycube.validate)[0] == {'FINISHED'}
    finished(bpy.ops.polycube.generate)
    assert src.mode == 'EDIT'
    assert src.polycube.polycube_object is not None
    # Unmark a seam in the edit-mesh only: Validate must see it.
    bm = bmesh.from_edit_mesh(src.data)
    next(e for e in bm.edges if e.seam).seam = False
    bmesh.update_edit_mesh(src.data)
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'CANCELLED'} and "Invalid graph" in msg
    bpy.ops.object.mode_set(mode='OBJECT')


def test_mesh_changed_since_generate(fresh, pc):
    import polycube_shape_space.state as state
    src, truth = from_generator(pc, genus=0, seed=83, target_triangles=2000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    src.data.vertices[0].co.x += 0.01
    src.data.update()
    res, msg = run(bpy.ops.polycube.validate)
    assert res == {'FINISHED'}
    assert "changed since the last Generate" in src.polycube.status
    # After a new session the Solution cannot be rebuilt from a changed mesh: say so.
    state.clear_cache()
    src.polycube.coefficients[0].value = 0.01
    assert "changed since the last Generate" in src.polycube.slider_message
    res, msg = run(bpy.ops.polycube.reset_sliders)
    assert res == {'CANCELLED'} and "changed since the last Generate" in msg
    finished(bpy.ops.polycube.generate)
    assert "mesh changed since the last Generate" in src.polycube.status


def test_polycube_object_in_edit_mode(fresh, pc):
    src, truth = from_generator(pc, genus=0, seed=84, target_triangles=2000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    obj = src.polycube.polycube_object
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    src.polycube.coefficients[0].value = 0.01
    assert "Edit Mode" in src.polycube.slider_message
    # Generate from the polycube object in Edit Mode (after picking constraint edges) works
    # and returns to Edit Mode.
    finished(bpy.ops.polycube.generate)
    assert obj.mode == 'EDIT' and src.polycube.polycube_object == obj
    bpy.ops.object.mode_set(mode='OBJECT')


def test_panel_draws_without_crash(fresh, pc):
    # Panels only draw; drawing needs a window, so check the classes and their poll instead.
    import polycube_shape_space.panels as panels
    src, truth = from_generator(pc, genus=0, seed=85, target_triangles=1500)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    for cls in panels._classes:
        assert getattr(bpy.types, cls.__name__, None) is not None
        if hasattr(cls, "poll") and issubclass(cls, bpy.types.Panel):
            assert cls.poll(bpy.context) in (True, False)
    assert panels.POLYCUBE_PT_shape_space.poll(bpy.context)
    assert panels.POLYCUBE_PT_constraints.poll(bpy.context)
    assert panels.POLYCUBE_PT_mesh.poll(bpy.context)


def test_native_module_missing_registers_and_says_why(tmp_path):
    # A fresh interpreter where `import polycube` fails: registration works, operators and the
    # panel report why.
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "polycube.py").write_text("raise ImportError('simulated broken build')\n")
    script = textwrap.dedent("""
        import os, sys, tempfile
        sys.path.insert(0, %r)
        d = tempfile.mkdtemp()
        os.symlink(%r, os.path.join(d, "polycube_shape_space"))
        sys.path.insert(0, d)
        import bpy, addon_utils
        addon_utils.enable("polycube_shape_space", default_set=True, handle_error=None)
        from polycube_shape_space import native
        assert native.module() is None
        assert "simulated broken build" in native.error(), native.error()
        bpy.ops.mesh.primitive_cube_add()
        try:
            bpy.ops.polycube.validate()
            raise SystemExit("validate should have failed")
        except RuntimeError as e:
            assert "could not be loaded" in str(e), e
        assert hasattr(bpy.types, "POLYCUBE_PT_main")
        print("NATIVE-MISSING-OK")
    """ % (str(fake), os.path.join(ROOT, "addon")))
    env = dict(os.environ, POLYCUBE_BUILD_DIR=str(fake))
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, timeout=120)
    assert "NATIVE-MISSING-OK" in out.stdout, out.stdout + out.stderr
