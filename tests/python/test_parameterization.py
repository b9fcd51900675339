"""Solution.parameterize() and `polycube param`: the polycube mesh checked independently of the
code that makes it — every triangle in its face's plane, positive area with the face's outward
orientation, and the areas of each face adding up to the face polygon's area."""
import json
import subprocess
import time

import numpy as np
import pytest

import polycube
from conftest import generated, write_obj


def polygon_area(P, axis):
    """Signed area of a polygon (k, 3) in the plane normal to `axis`, by the shoelace formula."""
    u, v = (axis + 1) % 3, (axis + 2) % 3
    x, y = P[:, u], P[:, v]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def check_bijective(s, p):
    V, F, fp = p["V"], p["F"], p["face_patch"]
    axis, sign = s.patch_axis[fp], s.patch_sign[fp]
    # in the plane of the face
    for k in range(3):
        assert np.abs(V[F[:, k], axis] - s.offsets[fp]).max() < 1e-9
    # positive area seen from outside, not degenerate
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    normal = np.cross(b - a, c - a)
    area = 0.5 * normal[np.arange(len(F)), axis] * sign
    face_area = np.zeros(s.patches)
    for poly, patch in zip(s.polygons, s.polygon_patch):
        face_area[patch] += abs(polygon_area(s.node_positions[poly], s.patch_axis[patch]))
    assert (area > 1e-12 * face_area[fp]).all()
    # the triangles tile each face
    covered = np.bincount(fp, weights=area, minlength=s.patches)
    assert np.allclose(covered, face_area, rtol=1e-9, atol=0)


@pytest.mark.parametrize("genus", [0, 1, 2, 3])
def test_polycube_mesh_is_bijective(genus):
    r = generated(seed=70 + genus, genus=genus)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    p = s.parameterize()
    assert p["inverted"] == 0 and p["degenerate"] == 0
    check_bijective(s, p)
    n = len(r["V"])
    assert len(p["V"]) == n + p["split_vertices"]
    assert np.allclose(p["V_mesh"][:n], r["V"])          # original vertices keep their index
    assert p["uv"].shape == (3 * len(p["F"]), 2)
    assert p["uv"].min() >= 0 and p["uv"].max() <= 1
    assert p["dirichlet_mean"] >= 4 - 1e-9 and p["area_ratio_mean"] >= 1 - 1e-9


def test_solution_keeps_the_mesh_it_was_solved_from():
    r = generated(seed=74, genus=1)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    p = s.parameterize()
    assert p["inverted"] == 0 and np.allclose(p["V_mesh"][:len(r["V"])], r["V"])
    # The mesh cannot be passed again, so not in another triangle order either (that hung).
    reordered = r["F"][::-1].copy()
    t0 = time.perf_counter()
    for call in (lambda: s.parameterize(r["V"], reordered),
                 lambda: s.parameterize(V=r["V"], F=reordered),
                 lambda: s.quad_mesh(r["V"], reordered),
                 lambda: s.hex_mesh(r["V"], reordered)):
        with pytest.raises(TypeError):
            call()
    assert time.perf_counter() - t0 < 0.5


def test_parameterize_at_slider_values_follows_the_sliders():
    r = generated(seed=75, genus=1)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    c = np.zeros(s.dimension)
    c[0] = 0.02
    p = s.parameterize(coefficients=c)
    moved = s.free_patches[0]
    on = p["face_patch"] == moved
    assert np.allclose(p["V"][p["F"][on], s.patch_axis[moved]], s.offsets_for(c)[moved])
    # at(): the same point of the shape space as a Solution of its own
    at = s.at(c)
    assert np.array_equal(at.offsets, s.offsets_for(c)) and at.valid
    assert np.array_equal(at.parameterize()["V"], p["V"])
    with pytest.raises(ValueError):
        s.at(np.zeros(s.dimension + 1))


def test_relax_lowers_the_distortion_and_keeps_the_seams():
    r = generated(seed=77, genus=1, bend=0.6)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    tutte = s.parameterize(relax=False)
    relaxed = s.parameterize()                              # relax=True by default
    for p in (tutte, relaxed):
        check_bijective(s, p)
    assert relaxed["dirichlet_mean"] < tutte["dirichlet_mean"]
    seam = np.unique(r["seams"])
    assert np.array_equal(relaxed["V"][seam], tutte["V"][seam])
    none = s.parameterize(relax_iterations=0)
    assert np.array_equal(none["V"], tutte["V"])
    area_weighted = s.parameterize(relax_theta=0.5)
    check_bijective(s, area_weighted)
    assert area_weighted["area_ratio_mean"] < relaxed["area_ratio_mean"]
    for bad in (dict(relax_iterations=-1), dict(relax_theta=1.5)):
        with pytest.raises(ValueError):
            s.parameterize(**bad)


def test_cli_param_writes_the_polycube_mesh_with_uvs(cli, tmp_path):
    r = generated(seed=76, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    res = subprocess.run([cli, "param", str(tmp_path / "m.obj"), "-o", str(tmp_path / "p.obj"),
                          "--json", str(tmp_path / "p.json")], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    j = json.load(open(tmp_path / "p.json"))["parameterization"]
    assert j["inverted"] == 0 and j["degenerate"] == 0
    m = polycube.read_mesh(str(tmp_path / "p.obj"))
    assert len(m["V"]) == len(r["V"]) + j["split_vertices"]
    # The UVs are the file's alone: one `vt` per triangle corner, referenced as v/vt.
    lines = open(tmp_path / "p.obj").read().split("\n")
    vt = [l for l in lines if l.startswith("vt ")]
    f = [l for l in lines if l.startswith("f ")]
    assert len(f) == len(m["F"])
    assert len(vt) == 3 * len(f) and all("/" in t for t in f[0].split()[1:])
