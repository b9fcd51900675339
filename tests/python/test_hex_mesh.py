"""hex_mesh from Python and `polycube hex` on the command line."""
import json
import subprocess

import numpy as np
import pytest

import polycube
import mesh_checks
from conftest import diagonal, generated, write_obj


def scaled_jacobians(V, H):
    return mesh_checks.hex_corner_jacobians(np.asarray(V), np.asarray(H)).min(axis=1)


def enclosed_volume(V, faces):
    """Volume inside outward polygons of one size, (m, k) vertex ids (divergence theorem, each
    polygon fanned round its centre, so that a face shared by two hexes cancels whatever vertex
    it starts at)."""
    p = np.asarray(V, dtype=np.float64)[np.asarray(faces, dtype=np.int64)]
    c = np.broadcast_to(p.mean(axis=1, keepdims=True), p.shape)
    return float(np.einsum("fkx,fkx->", c, np.cross(p, np.roll(p, -1, axis=1))) / 6)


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
    B = mesh_checks.hex_boundary(H)
    assert mesh_checks.closed_oriented(B)
    verts = set(B.reshape(-1).tolist())
    assert len(verts) - 2 * len(B) + len(B) == 2 - 2 * genus == h["boundary_euler"]
    assert verts == set(range(h["surface"]))
    # The hexes fill what their boundary encloses, without overlap (all positive, volumes adding
    # up), and that is the input's volume up to the boundary's approximation.
    hexes = enclosed_volume(V, np.asarray(H)[:, mesh_checks.HEX_FACES].reshape(-1, 4))   # their sum
    assert hexes == pytest.approx(enclosed_volume(V, B), rel=1e-9)
    assert enclosed_volume(V, B) == pytest.approx(enclosed_volume(r["V"], r["F"]), rel=0.03)
    assert h["hausdorff"] < 0.05
    # Consecutive stages: the total is their sum, nothing counted twice.
    steps = {"solve", "surface", "grid", "harmonic", "untangle", "smooth", "quality"}
    assert set(h["time_ms"]) == steps | {"total"}
    assert h["time_ms"]["total"] == pytest.approx(sum(h["time_ms"][k] for k in steps))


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
    if ext == ".vtk":  # the cells' scaled Jacobians, as another reader sees them
        import meshio
        m = meshio.read(path)
        assert np.array_equal(m.cells_dict["hexahedron"], H)
        np.testing.assert_allclose(m.cell_data["scaled_jacobian"][0].ravel(), scaled_jacobians(V, H), atol=1e-12)
    with pytest.raises(ValueError):
        polycube.write_hex_mesh(str(tmp_path / "hex.obj"), V, H)
    with pytest.raises(ValueError, match="missing vertices"):
        polycube.hex_scaled_jacobians(V[:3], H)
