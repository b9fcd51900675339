"""quad_mesh / quad_quality from Python and `polycube quads` on the command line."""
import json
import subprocess
from collections import Counter

import numpy as np
import pytest

import mesh_checks
import polycube
from conftest import diagonal, generated, write_obj


def edge_counts(Q):
    return Counter(tuple(sorted((int(q[k]), int(q[(k + 1) % 4])))) for q in Q for k in range(4))


def valences(Q, n):
    v = np.zeros(n, int)
    for a, b in edge_counts(Q):
        v[a] += 1
        v[b] += 1
    return v


@pytest.mark.parametrize("genus", [0, 1, 2, 3])
def test_quad_mesh_is_closed_quads_on_the_surface(genus):
    r = generated(seed=40 + genus, genus=genus)
    q = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=0.04, level=1)
    V, Q = q["V"], q["Q"]
    assert Q.shape[1] == 4 and len(Q) == 4 * q["coarse_faces"] == q["faces"]
    counts = edge_counts(Q)
    assert set(counts.values()) == {2}
    assert len(V) - len(counts) + len(Q) == 2 - 2 * genus == q["euler"]
    assert q["min_scaled_jacobian"] > 0 and q["turned_over"] == 0 and not q["onto_solution"]
    assert q["hausdorff"] < 0.02
    # Irregular exactly at the corners: valence 3 or 5 there, 4 everywhere else.
    val = valences(Q, len(V))
    corner = np.zeros(len(V), bool)
    corner[q["node_vertex"]] = True
    assert q["irregular"] == q["corners"] == r["nodes"]
    assert set(val[corner]) <= {3, 5} and set(val[~corner]) == {4}
    # The corners are the seam graph's nodes on the input.
    sol = q["solution"]
    assert np.allclose(V[q["node_vertex"]], r["V"][sol.node_vertices], atol=1e-9 * diagonal(r["V"]))
    assert set(q["time_ms"]) >= {"solve", "integer", "param", "layout", "refine", "pull_back", "total"}


def test_face_target_levels_and_catmark():
    r = generated(seed=45, genus=1)
    for level, scheme in [(0, "bilinear"), (2, "catmark")]:
        q = polycube.quad_mesh(r["V"], r["F"], r["seams"], faces=6000, level=level, scheme=scheme)
        assert len(q["Q"]) == 4 ** level * q["coarse_faces"]
        assert abs(len(q["Q"]) / 6000 - 1) < 0.15
        assert q["min_scaled_jacobian"] > 0 and q["irregular"] == r["nodes"]


def test_quad_quality_of_any_quad_mesh():
    V = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], float)
    Q = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    T = np.vstack([Q[:, [0, 1, 2]], Q[:, [0, 2, 3]]])
    d = polycube.quad_quality(V, Q, V, T)
    assert d["faces"] == 6 and d["irregular"] == 8 and d["euler"] == 2
    assert d["min_scaled_jacobian"] == pytest.approx(1) and d["hausdorff"] == pytest.approx(0, abs=1e-15)
    assert d["turned_over"] == 0
    # Two quads reversed: their scaled Jacobian stays 1, only turned_over sees them.
    flipped = Q.copy()
    flipped[[1, 4]] = flipped[[1, 4], ::-1]
    f = polycube.quad_quality(V, flipped, V, T)
    assert f["inverted"] == 0 and f["min_scaled_jacobian"] == pytest.approx(1) and f["turned_over"] == 2
    # Per quad: which ones fold against the cube (the two reversed), Verdict's 1 for all.
    assert np.array_equal(f["surface_jacobian"], [1, -1, 1, 1, -1, 1])
    assert np.array_equal(f["scaled_jacobian"], np.ones(6)) and f["folded"] == 2
    with pytest.raises(ValueError):
        polycube.quad_quality(V, Q + 8, V, T)


def test_bad_arguments_raise():
    r = generated(seed=46)
    with pytest.raises(ValueError):
        polycube.quad_mesh(r["V"], r["F"], r["seams"], size=0.05, faces=100)
    with pytest.raises(ValueError):
        polycube.quad_mesh(r["V"], r["F"], r["seams"], level=9)
    with pytest.raises(ValueError):
        polycube.quad_mesh(r["V"], r["F"], r["seams"], scheme="loop")
    for creases in (-1, 180, float("nan")):
        with pytest.raises(ValueError, match="creases"):
            polycube.quad_mesh(r["V"], r["F"], r["seams"], creases=creases)
    with pytest.raises(TypeError):
        polycube.quad_mesh(r["V"], r["F"], r["seams"], no_such_option=1)
    with pytest.raises(polycube.PolycubeError) as e:
        polycube.quad_mesh(r["V"], r["F"][1:], r["seams"])
    assert e.value.code == "open_mesh"


def folding():
    """A strongly smoothed polycube whose quads at coarse cells fold without the untangling."""
    return polycube.random_polycube(seed=4, genus=0, target_triangles=3000, smooth=1.0)


def test_untangle_unfolds_and_keeps_the_connectivity():
    r = folding()
    off = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=0.1, untangle=False)
    on = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=0.1)
    assert off["inverted"] > 0 and off["min_scaled_jacobian"] <= 0
    assert on["inverted"] == 0 and on["min_scaled_jacobian"] > 0
    assert on["mean_scaled_jacobian"] >= off["mean_scaled_jacobian"] - 0.002
    for key in ("Q", "face_patch", "node_vertex", "V_polycube"):
        assert np.array_equal(on[key], off[key]), key
    assert np.array_equal(on["V"][on["node_vertex"]], off["V"][off["node_vertex"]])
    moved = np.linalg.norm(on["V"] - off["V"], axis=1) > 0
    assert 0 < moved.sum() < len(on["V"]) / 4      # local: a few rings around the folds
    assert on["time_ms"]["untangle"] > 0


def test_cli_quads(cli, tmp_path):
    r = generated(seed=47, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = subprocess.run([cli, "quads", str(tmp_path / "m.obj"), "--faces", "3000", "--level", "1",
                        "--scheme", "catmark", "-o", str(tmp_path / "q.obj"), "--json", str(tmp_path / "q.json")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "q.json"))["quads"]
    faces = [l for l in open(tmp_path / "q.obj") if l.startswith("f ")]
    assert len(faces) == j["faces"] and all(len(f.split()) == 5 for f in faces)
    assert j["irregular"] == j["corners"] == r["nodes"] and j["euler"] == 0
    assert j["min_scaled_jacobian"] > 0 and j["inverted"] == 0 and "untangle" in j["time_ms"]
    assert j["turned_over"] == 0 and j["onto_solution"] is False


def test_cli_untangle_switch(cli, tmp_path):
    r = folding()
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    inverted = {}
    for switch in ("on", "off"):
        p = subprocess.run([cli, "quads", str(tmp_path / "m.obj"), "--size", "0.1", "--untangle", switch,
                            "--json", str(tmp_path / "q.json")], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        inverted[switch] = json.load(open(tmp_path / "q.json"))["quads"]["inverted"]
    assert inverted["on"] == 0 < inverted["off"]
    p = subprocess.run([cli, "quads", str(tmp_path / "m.obj"), "--untangle", "maybe"], capture_output=True, text=True)
    assert p.returncode == 2


def longest_arc_lengthened(s, size):
    """The longest arc of the solution s and the whole number of cells of `size` nearest 1.3
    times its length."""
    a = int(np.argmax(np.abs(s.arc_lengths)))
    return a, int(round(1.3 * s.arc_lengths[a] / size))


def test_prescribed_length_is_kept_in_whole_cells():
    # Keyword constraints reach both the solve and the integer polycube (and are read with the
    # GIL held: empty lists used to crash).
    r = generated(seed=44, genus=1)
    size = 0.04
    a, cells = longest_arc_lengthened(polycube.solve(r["V"], r["F"], r["seams"]), size)
    q = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=size, lengths=[(a, cells * size)],
                           separations=[])
    assert q["arc_cells"][a] == cells
    assert q["min_scaled_jacobian"] > 0


def test_solution_meshes_with_its_own_mesh_and_constraints():
    # Solution.quad_mesh / hex_mesh solve nothing: the module's functions are solve() and them.
    r = generated(seed=44, genus=1)
    size = 0.04
    a, cells = longest_arc_lengthened(polycube.solve(r["V"], r["F"], r["seams"]), size)
    kw = dict(lengths=[(a, cells * size)])
    s = polycube.solve(r["V"], r["F"], r["seams"], **kw)
    q = s.quad_mesh(size=size)
    assert q["arc_cells"][a] == cells and q["solution"] is s
    assert "solve" not in q["time_ms"]
    via_module = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=size, **kw)
    assert "solve" in via_module["time_ms"]
    for key in ("V", "Q", "V_polycube"):
        assert np.array_equal(q[key], via_module[key])
    h = s.hex_mesh(size=0.1)
    assert np.array_equal(h["H"], polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.1, **kw)["H"])


@pytest.mark.real
@pytest.mark.parametrize("name", ["elk", "couplingdown"])
def test_folded_quads_are_the_independent_checks(cgal_off, name):
    # Coarse meshes where quads fold over the input at 4,000 quads, many corners lying over an
    # input edge, where the better of its two triangles judges (couplingdown: 5 folded so, 40 by
    # the worse): the figure the CLI warns with and Blender shows is the independent check's,
    # for the quads and (elk's) for the hexes' boundary.
    m = polycube.read_mesh(str(cgal_off(name)))
    V, F = m["V"], m["F"]
    p = polycube.propose(V, F)
    s = polycube.solve(V, F, p["seams"])
    surface = mesh_checks.Surface(V, F)
    q = s.quad_mesh(faces=4000)
    sj = mesh_checks.quad_corner_jacobians(q["V"], q["Q"], surface).min(axis=1)
    assert q["folded"] == (sj <= 0).sum() > 0
    assert q["min_surface_jacobian"] == pytest.approx(sj.min(), abs=1e-12)
    # Quad by quad (what Blender colours and selects): the same quads, the same figures.
    assert q["surface_jacobian"].shape == (len(q["Q"]),)
    assert np.array_equal(q["surface_jacobian"] <= 0, sj <= 0)
    np.testing.assert_allclose(q["surface_jacobian"], sj, atol=1e-9)
    assert (q["scaled_jacobian"] <= 0).sum() == q["inverted"]
    assert q["scaled_jacobian"].min() == q["min_scaled_jacobian"]
    # The untangling moves vertices, never an edge down to nothing (the scaled Jacobian does not
    # see lengths): every quad's shortest edge keeps a tenth of what it was as pulled back.
    pulled = s.quad_mesh(faces=4000, untangle=False)
    assert np.array_equal(pulled["Q"], q["Q"])

    def shortest(m):
        return np.linalg.norm(m["V"][m["Q"]] - m["V"][np.roll(m["Q"], 1, axis=1)], axis=2).min(axis=1)

    assert (shortest(q) >= 0.1 * shortest(pulled) * (1 - 1e-9)).all()
    # Those left under 1 % of the median quad's shortest edge are what the figures call crushed.
    assert q["crushed"] == mesh_checks.crushed(shortest(q))
    assert not np.allclose(q["V"], pulled["V"])
    if name != "elk":   # couplingdown's hexes take 40 s and test nothing elk's 23 folded do not
        return
    h = s.hex_mesh(cells=1000)
    B = mesh_checks.hex_boundary(h["H"])
    boundary = mesh_checks.quad_corner_jacobians(h["V"], B, surface).min(axis=1)
    assert h["boundary_folded"] == (boundary <= 0).sum()
    # Quad by quad: the same boundary quads, the same figures.
    assert np.array_equal(np.unique(np.sort(h["boundary"], axis=1), axis=0),
                          np.unique(np.sort(B, axis=1), axis=0))
    np.testing.assert_allclose(np.sort(h["boundary_surface_jacobian"]), np.sort(boundary), atol=1e-9)
    assert np.array_equal(h["scaled_jacobian"] <= 0, mesh_checks.hex_corner_jacobians(h["V"], h["H"]).min(axis=1) <= 0)


def verdict_quad_jacobians(V, Q):
    """Verdict's quad scaled Jacobian, per quad: the least corner's normalized cross product of
    its edges, dotted with the unit normal at the quad's centre (of its two mid-lines)."""
    p = V[Q]
    n = np.cross(p[:, 1] - p[:, 0] + p[:, 2] - p[:, 3], p[:, 3] - p[:, 0] + p[:, 2] - p[:, 1])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    into, out = p - np.roll(p, 1, axis=1), np.roll(p, -1, axis=1) - p
    c = np.cross(into, out) / (np.linalg.norm(into, axis=2) * np.linalg.norm(out, axis=2))[..., None]
    return np.einsum("qkx,qx->qk", c, n).min(axis=1)


@pytest.mark.real
def test_cli_quads_vtk_carries_each_quads_figures(cli, cgal_off, tmp_path):
    # elk folds quads at 4,000: the .vtk's cell scalars are, quad by quad, the independent
    # checks' of the file's own quads (ParaView colours by them); the .mesh has the same quads.
    m = polycube.read_mesh(str(cgal_off("elk")))
    seams = tmp_path / "elk.obj"
    subprocess.run([cli, "propose", str(cgal_off("elk")), "-o", str(seams)], check=True,
                   capture_output=True, timeout=600)

    def quads(out):
        return subprocess.run([cli, "quads", str(seams), "--faces", "4000", "-o", str(out),
                               "--json", str(tmp_path / "q.json")], capture_output=True, text=True, timeout=600)

    p = quads(tmp_path / "q.vtk")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "q.json"))["quads"]
    V, Q = mesh_checks.read_cells(str(tmp_path / "q.vtk"), "quad")
    assert len(Q) == j["faces"] and mesh_checks.closed_oriented(Q)
    import meshio
    data = meshio.read(tmp_path / "q.vtk").cell_data
    surface = mesh_checks.quad_corner_jacobians(V, Q, mesh_checks.Surface(m["V"], m["F"])).min(axis=1)
    assert (surface <= 0).sum() == j["folded"] > 0
    np.testing.assert_allclose(data["surface_jacobian"][0].ravel(), surface, atol=1e-9)
    np.testing.assert_allclose(data["scaled_jacobian"][0].ravel(), verdict_quad_jacobians(V, Q), atol=1e-9)
    assert quads(tmp_path / "q.mesh").returncode == 0
    V2, Q2 = mesh_checks.read_cells(str(tmp_path / "q.mesh"), "quad")
    assert np.array_equal(Q2, Q) and np.allclose(V2, V, rtol=0, atol=1e-12 * diagonal(V))
    p = quads(tmp_path / "missing" / "q.vtk")
    assert p.returncode == 1 and "q.vtk" in p.stderr and not (tmp_path / "missing").exists()
