"""The whole flow on the CAD parts of tests/cad/make_parts.py (OpenCASCADE through gmsh, meshed at
1.5 % of the diagonal): proposed seams, a valid polycube, a bijective map, quads and hexes at
about 4,000 surface cells, each judged by the independent checks of mesh_checks (per-corner
Jacobians recomputed from the arrays, quads signed by the input triangle under each corner).
Prints the table the README shows (pytest -s). The 100K-triangle part is a benchmark
(bench/cad_table.py, BM_HexMeshCad), not a test."""
import sys
import time

import numpy as np
import pytest

import mesh_checks
import polycube
from conftest import BUILD, ROOT

sys.path.insert(0, str(ROOT / "tests" / "cad"))
import make_parts  # noqa: E402

pytestmark = [pytest.mark.real, pytest.mark.slow]

PARTS = [name for name, part in make_parts.PARTS.items() if not part.extra]
ROWS = []


@pytest.fixture(scope="session")
def part_dir():
    d = BUILD / "cad"
    d.mkdir(exist_ok=True)
    return d


def load(part_dir, name):
    path = part_dir / f"{name}.obj"
    if not path.exists():
        make_parts.build(name, str(path))
    m = polycube.read_mesh(str(path))
    return m["V"], m["F"]


@pytest.mark.parametrize("name", PARTS)
def test_cad_part_goes_through(part_dir, name):
    V, F = load(part_dir, name)
    genus = make_parts.PARTS[name].genus
    p = polycube.propose(V, F)
    assert p["valid"] and p["embeds"] and p["maps"], (p["errors"], p["embedding_errors"], p["map_errors"])
    s = polycube.solve(V, F, p["seams"])
    assert s.valid and s.genus == genus
    m = s.parameterize()
    assert m["inverted"] == 0 and m["degenerate"] == 0

    surface = mesh_checks.Surface(V, F)
    q = s.quad_mesh(faces=4000)
    quad_sj = mesh_checks.quad_corner_jacobians(q["V"], q["Q"], surface).min(axis=1)
    assert mesh_checks.closed_oriented(q["Q"])
    assert (quad_sj <= 0).sum() == 0, f"{(quad_sj <= 0).sum()} quads folded against the input"
    assert q["folded"] == 0 and q["min_surface_jacobian"] == pytest.approx(quad_sj.min(), abs=1e-12)

    t0 = time.perf_counter()
    h = s.hex_mesh(cells=4000)
    hex_s = time.perf_counter() - t0
    hex_sj = mesh_checks.hex_corner_jacobians(h["V"], h["H"]).min(axis=1)
    B = mesh_checks.hex_boundary(h["H"])
    boundary_sj = mesh_checks.quad_corner_jacobians(h["V"], B, surface).min(axis=1)
    assert mesh_checks.closed_oriented(B)
    assert (hex_sj <= 0).sum() == 0 and h["inverted"] == 0, f"{(hex_sj <= 0).sum()} hexes inverted"
    assert (boundary_sj <= 0).sum() == 0 and h["boundary_folded"] == 0, \
        f"{(boundary_sj <= 0).sum()} boundary quads folded"
    # The goal on every part: no corner under 0.2 (the worst, the pipe's bend, reaches 0.22).
    assert quad_sj.min() >= 0.2 and hex_sj.min() >= 0.2 and boundary_sj.min() >= 0.2, \
        (quad_sj.min(), hex_sj.min(), boundary_sj.min())
    # No hex crushed flat, which the scaled Jacobian does not see: none with its shortest edge
    # under 1 % of the median hex's (the smoothing had crushed 14 of the pipe's padding hexes, 11
    # of twisted_hole's). two_blocks_edge's solid pinches to nothing at the edge its blocks
    # share, and 4 hexes there are that thin.
    crushed = mesh_checks.crushed(mesh_checks.shortest_edges(h["V"], h["H"]))
    assert crushed == (4 if name == "two_blocks_edge" else 0), crushed
    assert h["crushed"] == crushed   # and the product says so
    ROWS.append((name, len(F), genus, p["charts"], len(h["H"]), hex_sj.min(), hex_sj.mean(),
                 boundary_sj.min(), len(q["Q"]), quad_sj.min(), hex_s))


@pytest.mark.parametrize("name,gain", [("corner5", 0.05), ("corner7", 0.05), ("block", None)])
def test_creases_put_quad_edges_on_sharp_edges_inside_faces(part_dir, name, gain):
    # The corner parts have sharp edges inside a face round their many-faced corner, where the
    # quads straddle them; with creases=45 their worst quad rises (0.455 -> 0.535), the quads
    # stay the same and none folds. The block's sharp edges all carry seams: nothing moves.
    V, F = load(part_dir, name)
    p = polycube.propose(V, F)
    s = polycube.solve(V, F, p["seams"])
    surface = mesh_checks.Surface(V, F)
    off, on = (s.quad_mesh(faces=4000, creases=c) for c in (0, 45))
    assert np.array_equal(off["Q"], on["Q"])
    worst = [mesh_checks.quad_corner_jacobians(q["V"], q["Q"], surface).min() for q in (off, on)]
    if gain is None:
        assert np.array_equal(off["V"], on["V"])
    else:
        assert worst[1] > worst[0] + gain and worst[1] >= 0.2, worst


def teardown_module():
    if not ROWS:
        return
    print("\n| part | triangles | genus | charts | hexes | hex min SJ | hex mean SJ | boundary min SJ "
          "| quads | quad min SJ | hex s |")
    print("|---|" + "---:|" * 10)
    for r in ROWS:
        print("| %s | %s | %d | %d | %s | %.3f | %.3f | %.3f | %s | %.3f | %.1f |"
              % (r[0], f"{r[1]:,}", r[2], r[3], f"{r[4]:,}", r[5], r[6], r[7], f"{r[8]:,}", r[9], r[10]))
