"""hex_mesh from Python and `polycube hex` on the command line."""
import json
import subprocess
from collections import Counter

import numpy as np
import pytest

import polycube
from conftest import diagonal, generated, write_obj

# VTK order: faces counter-clockwise seen from outside; corners with their three edge neighbours.
FACES = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
NEIGHBOURS = [(1, 3, 4), (2, 0, 5), (3, 1, 6), (0, 2, 7), (7, 5, 0), (4, 6, 1), (5, 7, 2), (6, 4, 3)]


def scaled_jacobians(V, H):
    """Verdict's hex scaled Jacobian, recomputed here: min over corners of the unit triple product."""
    out = np.full(len(H), np.inf)
    for k, (a, b, c) in enumerate(NEIGHBOURS):
        e = [V[H[:, n]] - V[H[:, k]] for n in (a, b, c)]
        t = np.einsum("ij,ij->i", e[0], np.cross(e[1], e[2]))
        out = np.minimum(out, t / np.prod([np.linalg.norm(x, axis=1) for x in e], axis=0))
    return out


def boundary(H):
    faces = Counter()
    oriented = {}
    for h in H:
        for f in FACES:
            q = tuple(int(h[i]) for i in f)
            faces[tuple(sorted(q))] += 1
            oriented[tuple(sorted(q))] = q
    return [oriented[k] for k, n in faces.items() if n == 1]


@pytest.mark.parametrize("genus", [0, 1, 3])
def test_hex_mesh_fills_the_input(genus):
    r = generated(seed=50 + genus, genus=genus)
    h = polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.05)
    V, H = h["V"], h["H"]
    assert H.shape[1] == 8 and len(H) == h["hexes"] == h["cells"] + h["padding"]
    assert h["padding"] == h["surface_cells"] == h["boundary_quads"]
    sj = scaled_jacobians(V, H)
    assert sj.min() > 0 and h["inverted"] == 0
    assert sj.min() == pytest.approx(h["min_scaled_jacobian"]) and sj.mean() == pytest.approx(h["mean_scaled_jacobian"])
    assert sum(h["histogram"]) == len(H)
    # The boundary: closed, oriented (every directed edge once, its reverse once), genus g.
    B = boundary(H)
    directed = Counter((q[k], q[(k + 1) % 4]) for q in B for k in range(4))
    assert set(directed.values()) == {1} and all((b, a) in directed for a, b in directed)
    verts = {v for q in B for v in q}
    assert len(verts) - len(directed) // 2 + len(B) == 2 - 2 * genus == h["boundary_euler"]
    assert verts == set(range(h["surface"]))
    # The tet map's volumes add up to the polycube's: cells * size^3 in local units.
    assert h["map_inverted"] == 0
    assert h["tet_volume"] == pytest.approx(h["cells"] * h["size"] ** 3, rel=1e-9)
    assert h["hausdorff"] < 0.05
    assert set(h["time_ms"]) >= {"solve", "integer", "param", "tets", "map", "grid", "pull_back", "smooth", "total"}


def test_padding_off_and_cell_count():
    r = generated(seed=55, genus=0)
    on = polycube.hex_mesh(r["V"], r["F"], r["seams"], cells=600)
    off = polycube.hex_mesh(r["V"], r["F"], r["seams"], cells=600, padding=False)
    assert off["padding"] == 0 and len(off["H"]) == off["cells"] == on["cells"]
    assert len(on["H"]) == on["cells"] + on["surface_cells"]
    assert off["min_scaled_jacobian"] > 0


def test_bad_arguments_raise():
    r = generated(seed=56)
    with pytest.raises(ValueError):
        polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.05, cells=100)
    with pytest.raises(ValueError):
        polycube.hex_mesh(r["V"], r["F"], r["seams"], size=-1)
    with pytest.raises(TypeError):
        polycube.hex_mesh(r["V"], r["F"], r["seams"], no_such_option=1)
    with pytest.raises(polycube.PolycubeError) as e:
        polycube.hex_mesh(r["V"], r["F"][1:], r["seams"])
    assert e.value.code == "open_mesh"


def read_mesh(path):
    words = open(path).read().split()
    i = words.index("Vertices")
    n = int(words[i + 1])
    V = np.array(words[i + 2:i + 2 + 4 * n], float).reshape(n, 4)[:, :3]
    i = words.index("Hexahedra")
    m = int(words[i + 1])
    H = np.array(words[i + 2:i + 2 + 9 * m], int).reshape(m, 9)[:, :8] - 1
    return V, H


def read_vtk(path):
    words = open(path).read().split()
    i = words.index("POINTS")
    n = int(words[i + 1])
    V = np.array(words[i + 3:i + 3 + 3 * n], float).reshape(n, 3)
    i = words.index("CELLS")
    m = int(words[i + 1])
    H = np.array(words[i + 3:i + 3 + 9 * m], int).reshape(m, 9)
    j = words.index("CELL_TYPES")
    assert (H[:, 0] == 8).all() and set(words[j + 2:j + 2 + m]) == {"12"}
    return V, H[:, 1:]


def test_cli_hex_writes_mesh_and_vtk(cli, tmp_path):
    r = generated(seed=57, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    results = {}
    for ext, reader in [("mesh", read_mesh), ("vtk", read_vtk)]:
        out = tmp_path / f"h.{ext}"
        p = subprocess.run([cli, "hex", str(tmp_path / "m.obj"), "--size", "0.06", "-o", str(out),
                            "--json", str(tmp_path / "h.json")], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        j = json.load(open(tmp_path / "h.json"))["hex"]
        V, H = reader(out)
        assert len(H) == j["hexes"] and len(V) == j["vertices"]
        assert scaled_jacobians(V, H).min() > 0
        assert j["boundary_euler"] == 0 and j["inverted"] == 0
        results[ext] = (V, H)
    assert np.array_equal(results["mesh"][1], results["vtk"][1])
    assert np.allclose(results["mesh"][0], results["vtk"][0], rtol=0, atol=1e-12 * diagonal(r["V"]))
    p = subprocess.run([cli, "hex", str(tmp_path / "m.obj"), "--padding", "maybe"], capture_output=True, text=True)
    assert p.returncode == 2


@pytest.mark.parametrize("ext", [".mesh", ".vtk"])
def test_write_and_read_back_from_python(tmp_path, ext):
    r = generated(seed=56, genus=1)
    h = polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.08)
    path = str(tmp_path / ("hex" + ext))
    polycube.write_hex_mesh(path, h["V"], h["H"])
    V, H = polycube.read_hex_mesh(path)
    assert np.array_equal(H, h["H"]) and np.array_equal(V, h["V"])
    sj = polycube.hex_scaled_jacobians(V, H)
    assert np.allclose(sj, h["scaled_jacobian"]) and np.allclose(sj, scaled_jacobians(V, H))
    with pytest.raises(ValueError):
        polycube.write_hex_mesh(str(tmp_path / "hex.obj"), V, H)
    with pytest.raises(ValueError, match="missing vertices"):
        polycube.hex_scaled_jacobians(V[:3], H)
