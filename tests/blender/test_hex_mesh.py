# Hex Mesh: the object <source>_hex (every hex face once, all quads, the boundary a closed
# surface of Euler characteristic 2 - 2g), the per-face scaled Jacobian and its material, the
# .mesh / .vtk file, the figures on Object.polycube and in the panel, replacement without
# orphans, progress and failure modes.

import os

import bpy
import numpy as np
import pytest

from helpers import (again_replaces_without_orphans, cgal_object, finished, float_attribute,
                     from_generator, int_attribute, meshed, move_source, output_quads,
                     positions, quads, refused_for_invalid_graph,
                     refused_in_edit_mode_of_output, refused_without_graph, run, selected)
from test_panels import draw_all, drawn

# Seeds whose hex meshes at the default cell size have no inverted hex.
GOOD = {0: 21, 1: 22, 2: 21}


def hex_meshed(pc, genus=0, generate=True, **kw):
    kw.setdefault("target_triangles", 2000)
    return meshed(pc, "hex", generate, genus=genus, seed=GOOD[genus], boxes=2, **kw)


def check_hex_mesh(src, truth, hobj):
    """Invariants of every hex mesh object; returns its quads and the boundary mask."""
    s = src.polycube
    me = hobj.data
    Q = output_quads(src, hobj, "_hex")
    assert len(np.unique(np.sort(Q, axis=1), axis=0)) == len(Q)     # shared faces merged
    assert len(np.unique(Q)) == len(me.vertices) == s.hex.vertices
    count = int_attribute(me, "hex_count")
    assert set(count.tolist()) <= {1, 2}
    assert count.sum() == 6 * s.hex.hexes                         # each hex has six faces
    # The boundary (faces of one hex): closed, every edge in two of its faces, genus g.
    boundary = count == 1
    edge_of_loop = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("edge_index", edge_of_loop)
    per_edge = np.bincount(edge_of_loop.reshape(-1, 4)[boundary].ravel(),
                           minlength=len(me.edges))
    used = per_edge > 0
    assert (per_edge[used] == 2).all()
    nv = len(np.unique(Q[boundary]))
    assert nv - int(used.sum()) + int(boundary.sum()) == 2 - 2 * truth["genus"]
    # The scaled Jacobian per face: in (0, 1], its minimum the reported one.
    sj = float_attribute(me, "scaled_jacobian")
    assert len(sj) == len(Q) and (sj > 0).all() and (sj <= 1 + 1e-6).all()
    assert sj.min() == pytest.approx(s.hex.min_scaled_jacobian, abs=1e-6)
    assert [m.name for m in me.materials] == ["Polycube scaled Jacobian"]
    # The boundary faces' figure against the source (none inside), folded where <= 0.
    surface = float_attribute(me, "surface_jacobian")
    assert np.array_equal(np.isnan(surface), ~boundary)
    assert int((surface[boundary] <= 0).sum()) == s.hex.boundary_folded
    # Figures on Object.polycube.
    assert 0 < s.hex.min_scaled_jacobian <= s.hex.mean_scaled_jacobian <= 1 + 1e-9
    assert s.hex.inverted == 0 and s.hex.hexes > 0
    assert (s.hex.boundary_folded > 0) == ("fold over the surface" in s.status)
    assert 0 <= s.hex.hausdorff < 0.05
    assert s.hex.cell > 0 and s.hex.time_ms > 0 and not s.hex.stale
    assert s.nodes == truth["nodes"] and s.graph_ok and len(s.problems) == 0
    assert "Hex mesh '%s'" % hobj.name in s.status
    return Q, boundary


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_hex_mesh_object(fresh, pc, genus):
    src, truth, hobj = hex_meshed(pc, genus=genus)
    Q, boundary = check_hex_mesh(src, truth, hobj)
    # The boundary lies on the source (the same figure as the core's).
    P = positions(hobj)
    V = positions(src)
    assert np.all(P.min(0) >= V.min(0) - 1e-3) and np.all(P.max(0) <= V.max(0) + 1e-3)


def test_material_colours_by_the_attribute(fresh, pc):
    src, truth, hobj = hex_meshed(pc)
    nt = hobj.data.materials[0].node_tree
    attr = next(n for n in nt.nodes if n.type == 'ATTRIBUTE')
    ramp = next(n for n in nt.nodes if n.type == 'VALTORGB')
    bsdf = next(n for n in nt.nodes if n.type == 'BSDF_PRINCIPLED')
    assert attr.attribute_name == "scaled_jacobian"
    links = {(lk.from_node.name, lk.to_node.name, lk.to_socket.identifier) for lk in nt.links}
    assert (attr.name, ramp.name, "Fac") in links and (ramp.name, bsdf.name, "Base Color") in links
    bad, good = ramp.color_ramp.evaluate(0.0), ramp.color_ramp.evaluate(1.0)
    assert bad[0] > 0.5 > bad[1] and good[1] > 0.5 > good[0]


@pytest.mark.parametrize("ext", [".vtk", ".mesh"])
def test_file_is_written(fresh, pc, tmp_path, ext):
    src, truth = from_generator(pc, genus=1, seed=GOOD[1], boxes=2, target_triangles=2000)
    s = src.polycube
    path = str(tmp_path / ("out" + ext))
    s.hex.filepath = path
    finished(bpy.ops.polycube.hex_mesh)
    assert os.path.getsize(path) > 0 and s.hex.written == path and path in s.status
    words = open(path).read().split()
    if ext == ".vtk":
        assert words[:2] == ["#", "vtk"]
        i = words.index("CELLS")
        assert int(words[i + 1]) == s.hex.hexes and int(words[i + 2]) == 9 * s.hex.hexes
        assert int(words[words.index("POINTS") + 1]) == s.hex.vertices
        assert int(words[words.index("CELL_TYPES") + 1]) == s.hex.hexes
    else:
        assert words[:2] == ["MeshVersionFormatted", "2"]
        assert int(words[words.index("Hexahedra") + 1]) == s.hex.hexes
        assert int(words[words.index("Vertices") + 1]) == s.hex.vertices
    check_hex_mesh(src, truth, s.hex.object)
    # Empty path: no file.
    os.remove(path)
    s.hex.filepath = ""
    assert run(bpy.ops.polycube.hex_mesh)[0] == {'FINISHED'}
    assert not os.path.exists(path) and s.hex.written == ""


def read_medit(path):
    """(V, H 0-based) of a MEDIT .mesh file of hexahedra."""
    words = open(path).read().split()
    i = words.index("Vertices")
    n = int(words[i + 1])
    V = np.array(words[i + 2:i + 2 + 4 * n], dtype=float).reshape(n, 4)[:, :3]
    i = words.index("Hexahedra")
    m = int(words[i + 1])
    return V, np.array(words[i + 2:i + 2 + 9 * m], dtype=np.int64).reshape(m, 9)[:, :8] - 1


def test_file_matches_the_object(fresh, pc, tmp_path):
    src, truth = from_generator(pc, genus=0, seed=GOOD[0], boxes=2, target_triangles=2000)
    s = src.polycube
    s.hex.filepath = str(tmp_path / "out.mesh")
    assert run(bpy.ops.polycube.hex_mesh)[0] == {'FINISHED'}
    V, H = read_medit(s.hex.filepath)
    from polycube_shape_space import hex_io
    Q, _ = hex_io.hex_faces(H)
    assert np.allclose(V[Q], positions(s.hex.object)[quads(s.hex.object.data)], atol=1e-5)
    sj = pc.hex_scaled_jacobians(V, H)
    assert sj.min() == pytest.approx(s.hex.min_scaled_jacobian, abs=1e-6)   # float32 props
    assert sj.mean() == pytest.approx(s.hex.mean_scaled_jacobian, abs=1e-6)


@pytest.mark.parametrize("name, problem", [
    ("out.obj", "neither .mesh nor .vtk"),
    (os.path.join("missing", "out.vtk"), "does not exist"),
    ("folder.vtk", "is a folder"),
])
def test_file_not_writable(fresh, pc, tmp_path, name, problem):
    src, truth = from_generator(pc, genus=0, seed=GOOD[0], boxes=2, target_triangles=2000)
    if name == "folder.vtk":
        (tmp_path / name).mkdir()
    src.polycube.hex.filepath = str(tmp_path / name)
    res, msg = run(bpy.ops.polycube.hex_mesh)
    assert res == {'CANCELLED'} and "Cannot write the hex mesh" in msg and problem in msg, msg
    assert src.polycube.hex.object is None and bpy.data.objects.get(src.name + "_hex") is None


def test_padding_and_cell_count(fresh, pc):
    src, truth, hobj = hex_meshed(pc)
    s = src.polycube
    padded = s.hex.hexes
    boundary_faces = int((int_attribute(hobj.data, "hex_count") == 1).sum())
    s.hex.padding = False
    assert run(bpy.ops.polycube.hex_mesh)[0] == {'FINISHED'}
    assert s.hex.object == hobj
    assert s.hex.hexes == padded - boundary_faces        # one padding hex per boundary quad
    s.hex.padding = True
    s.hex.sizing = 'CELLS'
    counts = []
    for cells in (300, 1200):
        s.hex.target_cells = cells
        finished(bpy.ops.polycube.hex_mesh)
        counts.append(s.hex.hexes)
        check_hex_mesh(src, truth, hobj)
    assert counts[0] < counts[1]


def test_again_replaces_without_orphans(fresh, pc):
    src, truth, hobj = hex_meshed(pc)
    again_replaces_without_orphans(src, "hex", "cell_size", (0.07, 0.05), "_hex")
    assert len([m for m in bpy.data.materials if m.name.startswith("Polycube scaled")]) == 1
    check_hex_mesh(src, truth, hobj)
    # Deleted: made again.
    bpy.data.objects.remove(hobj)
    finished(bpy.ops.polycube.hex_mesh)
    check_hex_mesh(src, truth, src.polycube.hex.object)


def test_moved_source_and_without_generate(fresh, pc):
    src, truth = from_generator(pc, genus=1, seed=GOOD[1], boxes=2, target_triangles=2000)
    move_source(src, scale=1.0)
    finished(bpy.ops.polycube.hex_mesh)
    check_hex_mesh(src, truth, src.polycube.hex.object)
    assert src.polycube.polycube_object is None          # nothing else was created


def test_figures_in_the_panel(fresh, pc, tmp_path):
    src, truth = from_generator(pc, genus=0, seed=GOOD[0], boxes=2, target_triangles=2000)
    log = draw_all(bpy.context)
    assert ("operator", "polycube.hex_mesh") in log
    for prop in ("hex.sizing", "hex.cell_size", "hex.padding", "hex.filepath"):
        assert ("prop", prop) in log
    assert ("prop", "hex.target_cells") not in log and ("prop", "hex.object") not in log
    src.polycube.hex.sizing = 'CELLS'
    assert ("prop", "hex.target_cells") in draw_all(bpy.context)
    src.polycube.hex.sizing = 'SIZE'
    src.polycube.hex.filepath = str(tmp_path / "panel.vtk")
    assert run(bpy.ops.polycube.hex_mesh)[0] == {'FINISHED'}
    s = src.polycube
    for active in (src, s.hex.object):
        labels = drawn("label", active)
        assert "Hexes %d   Vertices %d" % (s.hex.hexes, s.hex.vertices) in labels
        assert "Scaled Jacobian %.3f min" % s.hex.min_scaled_jacobian in labels
        assert "Scaled Jacobian %.3f mean" % s.hex.mean_scaled_jacobian in labels
        assert "Inverted 0" in labels
        assert any(t.startswith("Hausdorff") for t in labels)
        assert any("ms" in t and t.startswith("Cell") for t in labels)
        # The path is wrapped over lines, not cut.
        assert ("Written: %s" % s.hex.filepath).replace(" ", "") in "".join(labels).replace(
            " ", "")
    bpy.context.view_layer.objects.active = src
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    assert s.hex.stale
    assert any("Hex Mesh again" in t for t in drawn("label"))


def test_one_undo_step():
    import polycube_shape_space.mesher_operators as ops
    assert {'REGISTER', 'UNDO'} <= ops.POLYCUBE_OT_hex_mesh.bl_options


def test_hex_faces_and_jacobians_of_two_cubes(pc):
    from polycube_shape_space import hex_io
    V = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)], dtype=float)
    # VTK order: bottom 0-1-2-3 counter-clockwise from above, top 4-7 above it.
    H = np.array([[0, 1, 4, 3, 6, 7, 10, 9], [1, 2, 5, 4, 7, 8, 11, 10]])
    Q, hexes = hex_io.hex_faces(H)
    assert len(Q) == 11 and ((hexes[:, 1] >= 0).sum() == 1)
    shared = Q[hexes[:, 1] >= 0][0]
    assert sorted(shared.tolist()) == [1, 4, 7, 10]
    assert np.allclose(pc.hex_scaled_jacobians(V, H), 1.0)
    W = V.copy()
    W[7] = [1.0, 0.0, -1.0]                      # pushed through the bottom: inverted
    sj = pc.hex_scaled_jacobians(W, H)
    assert (sj < 0).all()
    assert np.allclose(hex_io.face_minimum(sj, hexes)[hexes[:, 1] >= 0], sj.min())
    W[1] = W[0]                                  # a zero-length edge: 0
    assert pc.hex_scaled_jacobians(W, H)[0] == 0
    with pytest.raises(ValueError, match="more than two hexes"):   # the core's face table
        hex_io.hex_faces(np.vstack([H, H[:1]]))


# ---------------------------------------------------------------------------------------------
# Failure modes: clear messages, nothing half-written

def test_no_graph(fresh, pc):
    refused_without_graph(pc, "hex")


def test_invalid_graph(fresh, pc):
    assert "hex mesh" in refused_for_invalid_graph(pc, "hex")


def test_mesh_changed_and_sliders_invalid(fresh, pc):
    src, truth, hobj = hex_meshed(pc, genus=1)
    s = src.polycube
    P = positions(hobj).copy()
    s.coefficients[0].value = 0.5
    assert not s.slider_valid and s.hex.stale
    res, msg = run(bpy.ops.polycube.hex_mesh)
    assert res == {'CANCELLED'} and "not valid" in msg and "Make Valid" in msg
    assert run(bpy.ops.polycube.reset_sliders)[0] == {'FINISHED'}
    src.data.vertices[0].co.x += 0.01
    src.data.update()
    res, msg = run(bpy.ops.polycube.hex_mesh)
    assert res == {'CANCELLED'} and "changed since the last Generate" in msg
    assert np.array_equal(positions(hobj), P)        # the last hexes are left alone


def test_too_many_hexes_is_refused(fresh, pc):
    # The core's guard (HexMeshOptions::max_hexes caps the surface cells) refuses it before any
    # grid is built; its message, with its code, is the report.
    src, truth, hobj = hex_meshed(pc)
    n = len(hobj.data.polygons)
    src.polycube.hex.cell_size = 1e-3
    res, msg = run(bpy.ops.polycube.hex_mesh)
    assert res == {'CANCELLED'} and "cells on the surface (cell size 0.001)" in msg, msg
    assert "more than max_cells" in msg and "[invalid_argument]" in msg
    assert len(hobj.data.polygons) == n


def test_hex_object_in_edit_mode(fresh, pc):
    src, truth, hobj = hex_meshed(pc)
    assert "hex meshing" in refused_in_edit_mode_of_output(src, "hex")


@pytest.mark.real
def test_select_bad_cells_selects_the_inverted_hexes(fresh, pc, tmp_path):
    # CGAL's cow at 2,000 cells keeps inverted hexes and folded boundary faces (its tail and
    # horns): Select Bad Cells selects in Edit Mode of the hex mesh exactly the faces of those
    # hexes (each face's figure is the least of its hexes') and the folded boundary faces.
    src = cgal_object(pc, tmp_path, "cow")
    finished(bpy.ops.polycube.propose_seams)
    finished(bpy.ops.polycube.generate)
    h = src.polycube.hex
    h.sizing, h.target_cells = 'CELLS', 2000
    h.filepath = str(tmp_path / "cow.mesh")
    finished(bpy.ops.polycube.hex_mesh)
    assert h.inverted > 0 and "Select Bad Cells" in drawn("button")
    # Crushed hexes (the scaled Jacobian does not see them), counted from the file: the figure,
    # the panel's line and the report's note.
    V, H = read_medit(h.filepath)
    edges = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
                      [0, 4], [1, 5], [2, 6], [3, 7]])
    shortest = np.linalg.norm(V[H[:, edges[:, 1]]] - V[H[:, edges[:, 0]]], axis=2).min(axis=1)
    assert h.crushed == (shortest < 0.01 * np.median(shortest)).sum() > 0
    assert "Crushed %d" % h.crushed in drawn("label")
    assert "%d hexes are crushed" % h.crushed in src.polycube.status
    me = h.object.data
    sj, surface = float_attribute(me, "scaled_jacobian"), float_attribute(me, "surface_jacobian")
    assert int((surface <= 0).sum()) == h.boundary_folded > 0
    finished(bpy.ops.polycube.select_bad_cells, output='HEX')
    assert h.object.mode == 'EDIT' and src.mode == 'OBJECT'
    bpy.ops.object.mode_set(mode='OBJECT')
    chosen = selected(me.polygons)
    assert chosen == set(np.flatnonzero((sj <= 0) | (surface <= 0)).tolist())
    assert 6 <= int((sj <= 0).sum()) <= 6 * h.inverted
