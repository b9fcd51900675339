# Findable and forgiving: every operator in F3 search and the Object > Polycube menu, the OBJ
# importer that keeps the seam graph, Propose Seams on a quad mesh.

import bpy
import numpy as np

from helpers import finished, quad_cube, run


def menu_operators(menu_draw):
    """The operators a menu's draw function (or a Menu class's draw) lists."""
    from test_panels import Layout
    log = []
    menu_draw(type("M", (), {"layout": Layout(log)})(), bpy.context)
    return {t for k, t in log if k == "operator"}


def test_every_operator_is_labelled_described_and_in_a_menu():
    import polycube_shape_space.operators as ops
    import polycube_shape_space.panels as panels
    for cls in ops._classes:
        assert "Polycube" in cls.bl_label, cls.bl_label          # F3 finds them by the name
        assert cls.__doc__ and len(cls.__doc__) > 20, cls.__name__   # the tooltip
    menus = {"VIEW3D_MT_object": panels._object_menu,
             "VIEW3D_MT_edit_mesh_edges": panels._edge_menu,
             "TOPBAR_MT_file_import": panels._import_menu,
             "TOPBAR_MT_file_export": panels._export_menu}
    for menu, fn in menus.items():
        assert fn in getattr(bpy.types, menu)._dyn_ui_initialize(), menu
    listed = set().union(*(menu_operators(fn) for fn in menus.values() if fn is not
                           panels._object_menu), menu_operators(panels.POLYCUBE_MT_object.draw))
    everything = {cls.bl_idname for cls in ops._classes}
    # Select Problem is the button of each problem in the Layout Graph panel.
    assert listed == everything - {"polycube.select_problem"}, everything - listed
    assert menu_operators(panels._edge_menu) == {"polycube.mark_graph", "polycube.clear_graph"}


def test_edge_menu_marks_and_clears_the_selected_edges(fresh, pc):
    from helpers import from_generator, select_only
    src, truth = from_generator(pc, genus=0, seed=5, target_triangles=1500)
    me = src.data
    seam = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seam)
    on, off = np.flatnonzero(seam)[:3], np.flatnonzero(~seam)[:2]
    select_only(src, edges=np.concatenate([on, off]))
    bpy.ops.object.mode_set(mode='EDIT')
    src.update_from_editmode()
    chosen = np.zeros(len(me.edges), dtype=bool)          # as Edit Mode flushed the selection
    me.edges.foreach_get("select", chosen)
    assert chosen[on].all() and chosen[off].all() and chosen.sum() < seam.sum()
    finished(bpy.ops.polycube.clear_graph, selected=True)
    bpy.ops.object.mode_set(mode='OBJECT')
    now = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", now)
    assert np.array_equal(now, seam & ~chosen)            # only the selected ones
    bpy.ops.object.mode_set(mode='EDIT')
    assert run(bpy.ops.polycube.mark_graph)[0] == {'FINISHED'}
    bpy.ops.object.mode_set(mode='OBJECT')
    me.edges.foreach_get("use_seam", now)
    assert np.array_equal(now, seam | chosen)
    assert run(bpy.ops.polycube.clear_graph)[0] == {'FINISHED'}   # the sidebar's: all of them
    me.edges.foreach_get("use_seam", now)
    assert not now.any()


def test_poll_says_why_an_operator_is_greyed_out(fresh):
    res = run(bpy.ops.polycube.generate)
    assert res[0] == {'CANCELLED'} and "No active object" in res[1]
    assert not bpy.ops.polycube.parameterize.poll()


def test_import_obj_with_seams(fresh, pc, tmp_path):
    r = pc.random_polycube(genus=1, seed=12, target_triangles=2000)
    path = tmp_path / "part.obj"
    with open(path, "w") as f:
        for v in r["V"]:
            f.write("v %.17g %.17g %.17g\n" % tuple(v))
        for t in np.asarray(r["F"]):
            f.write("f %d %d %d\n" % tuple(t + 1))
        for a, b in np.asarray(r["seams"]):
            f.write("l %d %d\n" % (a + 1, b + 1))
    finished(bpy.ops.polycube.import_obj, filepath=str(path))
    obj = bpy.context.active_object
    assert obj.name == "part" and len(obj.data.vertices) == len(r["V"])
    assert len(obj.data.polygons) == len(r["F"])
    seam = np.zeros(len(obj.data.edges), dtype=bool)
    obj.data.edges.foreach_get("use_seam", seam)
    assert seam.sum() == len(r["seams"])
    assert run(bpy.ops.polycube.validate)[0] == {'FINISHED'}
    s = obj.polycube
    assert (s.nodes, s.arcs, s.patches, s.genus) == (r["nodes"], r["arcs"], r["patches"], 1)
    res, msg = run(bpy.ops.polycube.import_obj, filepath=str(tmp_path / "missing.obj"))
    assert res == {'CANCELLED'} and "Cannot import" in msg


def test_propose_on_a_quad_mesh_marks_a_triangulated_copy(fresh, pc):
    cube = quad_cube(n=4)
    name, nf = cube.name, len(cube.data.polygons)
    seam0 = np.zeros(len(cube.data.edges), dtype=bool)
    cube.data.edges.foreach_get("use_seam", seam0)
    finished(bpy.ops.polycube.propose_seams)
    assert len(cube.data.polygons) == nf                 # the user's mesh is left as it was
    seam = np.zeros(len(cube.data.edges), dtype=bool)
    cube.data.edges.foreach_get("use_seam", seam)
    assert np.array_equal(seam, seam0)
    copy = bpy.data.objects[name + "_triangulated"]
    assert bpy.context.active_object == copy
    # The copy takes the mesh's place; the mesh is hidden (not changed), so they do not z-fight.
    assert cube.hide_get() and not copy.hide_get()
    assert np.array_equal(np.array(copy.matrix_world), np.array(cube.matrix_world))
    assert len(copy.data.polygons) == 2 * nf and all(p.loop_total == 3 for p in copy.data.polygons)
    assert copy.polycube.graph_ok and copy.polycube.patches >= 6
    assert "triangulated copy" in copy.polycube.status
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert copy.polycube.valid


def test_default_quad_cell_does_not_warn_on_the_example(fresh, pc):
    # The bundled example's shortest polycube edge is 0.035 of its diagonal: the default cell
    # must be no longer, or Quad Mesh warns that it stretched that edge.
    import os
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    res, msg = run(bpy.ops.polycube.import_obj,
                   filepath=os.path.join(root, "examples", "example.obj"))
    assert res == {'FINISHED'}, msg
    src = bpy.context.active_object
    finished(bpy.ops.polycube.quad_mesh)
    s = src.polycube
    assert s.quads.min_scaled_jacobian > 0 and s.quads.turned_over == 0
    assert "longer than the shortest" not in s.status and "folded" not in s.status
