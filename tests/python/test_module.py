import numpy as np
import pytest

import polycube
from conftest import diagonal, generated


@pytest.mark.parametrize("genus", [0, 1, 2, 3])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_validate_counts_match_generator(genus, seed):
    r = generated(seed=seed * 5 + genus, genus=genus)
    v = polycube.validate(r["V"], r["F"], r["seams"])
    assert v["ok"], v["errors"]
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops"):
        assert v[key] == r[key], key
    assert v["dimension"] == r["patches"] - 3
    assert v["arcs"] == 3 * v["patches"] - 3 * v["inner_loops"] - 6 + 6 * v["genus"]


def test_validate_lists_errors_with_codes_and_elements():
    r = generated(seed=2, deform=False)
    F = r["F"][1:]  # drop a triangle: the mesh is open along its three edges
    v = polycube.validate(r["V"], F, r["seams"])
    assert not v["ok"]
    codes = [e["code"] for e in v["errors"]]
    assert "open_mesh" in codes
    err = v["errors"][codes.index("open_mesh")]
    assert {tuple(sorted(e)) for e in err["edges"]} == {
        tuple(sorted((r["F"][0][i], r["F"][0][(i + 1) % 3]))) for i in range(3)}


def test_validate_bad_seam_valence():
    r = generated(seed=3, deform=False)
    seams = r["seams"][1:]  # a gap in one arc leaves seam ends
    degree = np.bincount(seams.ravel(), minlength=len(r["V"]))
    v = polycube.validate(r["V"], r["F"], seams)
    errs = [e for e in v["errors"] if e["code"] == "bad_seam_valence"]
    assert errs and sorted(errs[0]["vertices"]) == np.flatnonzero(degree == 1).tolist()
    assert set(errs[0]["vertices"]) <= set(r["seams"][0].tolist())


def test_wrong_shapes_raise_value_error():
    with pytest.raises(ValueError, match="V must have shape"):
        polycube.validate(np.zeros((3, 2)), np.zeros((1, 3), np.int32), np.zeros((0, 2), np.int32))
    with pytest.raises(ValueError, match="seams must have shape"):
        polycube.validate(np.zeros((3, 3)), np.zeros((1, 3), np.int32), np.zeros((4, 3), np.int32))


def test_solve_raises_polycube_error_with_code():
    r = generated(seed=4, deform=False)
    with pytest.raises(polycube.PolycubeError) as info:
        polycube.solve(r["V"], r["F"], r["seams"][2:])
    assert info.value.code == "bad_seam_valence"
    assert info.value.errors and info.value.errors[0]["vertices"]
    assert isinstance(info.value, ValueError)


def world_nodes(s):
    return s.scale * s.node_positions @ s.rotation.T + s.translation


@pytest.mark.parametrize("genus", [0, 1, 2, 3])
def test_exact_polycube_reproduces_corners(genus):
    r = generated(seed=40 + genus, genus=genus, deform=False)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    assert s.valid
    corner_of = {v: i for i, v in enumerate(r["corner_vertices"])}
    expected = r["corners"][[corner_of[v] for v in s.node_vertices]]
    err = np.abs(world_nodes(s) - expected).max()
    assert err < 1e-9 * diagonal(r["V"])


@pytest.mark.parametrize("tooth", [1e-4, 1e-3, 1e-2])
def test_comb_of_thin_teeth_comes_back_exact(tooth):
    # Teeth and gaps far below the default minimum length keep their size: no inflation.
    r = polycube.random_polycube(seed=3, teeth=40, tooth=tooth, target_triangles=8000)
    assert r["patches"] == 4 * 40 + 6
    s = polycube.solve(r["V"], r["F"], r["seams"])
    assert s.valid, s.errors
    corner_of = {v: i for i, v in enumerate(r["corner_vertices"])}
    expected = r["corners"][[corner_of[v] for v in s.node_vertices]]
    assert np.abs(world_nodes(s) - expected).max() < 1e-9 * diagonal(r["V"])


@pytest.mark.parametrize("genus", [0, 1, 2])
def test_deformed_polycube_is_valid_and_axis_parallel(genus):
    r = generated(seed=60 + genus, genus=genus)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    assert s.valid, s.errors
    assert s.dimension == s.patches - 3
    P = s.node_positions
    for (u, v), axis, L in zip(s.arc_nodes, s.arc_axis, s.arc_lengths):
        d = P[v] - P[u]
        assert abs(d[axis] - L) < 1e-12
        assert np.abs(np.delete(d, axis)).max() < 1e-12
        assert abs(L) >= 0.01 - 1e-12
    assert sum(s.curvature) == 4 * (2 - 2 * s.genus)
    assert all(p == 0 or p == c for p, c in zip(s.predetermined, s.curvature))


def test_sliders_move_one_patch_along_its_axis():
    r = generated(seed=7, genus=1)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    c = np.zeros(s.dimension)
    assert np.array_equal(s.evaluate(c), s.node_positions)
    i = s.dimension // 2
    c[i] = 0.05
    moved = s.evaluate(c) - s.node_positions
    patch = s.free_patches[i]
    axis = s.patch_axis[patch]
    changed = np.abs(moved).max(axis=1) > 0
    assert changed.any()
    assert np.allclose(moved[changed][:, axis], 0.05)
    assert np.abs(np.delete(moved, axis, axis=1)).max() == 0
    assert s.offsets_for(c)[patch] == pytest.approx(s.offsets[patch] + 0.05)


def test_check_flags_a_slider_that_collapses_an_arc():
    r = generated(seed=8)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    assert s.check(np.zeros(s.dimension))["valid"]
    slot = {p: i for i, p in enumerate(s.free_patches)}
    # Slide the patch at one end of an arc onto the plane of the patch at its other end.
    a, (u, v) = next((a, uv) for a, uv in enumerate(s.arc_nodes)
                     if s.node_patch[uv[1]][s.arc_axis[a]] in slot)
    pu, pv = s.node_patch[u][s.arc_axis[a]], s.node_patch[v][s.arc_axis[a]]
    c = np.zeros(s.dimension)
    c[slot[pv]] = s.offsets[pu] - s.offsets[pv]
    assert s.arc_lengths_for(c)[a] == pytest.approx(0, abs=1e-15)
    res = s.check(c)
    assert not res["valid"]
    assert a in res["zero_arcs"]
    assert any(e["code"] == "zero_length_arc" for e in res["errors"])


def test_prescribed_length_and_flip_are_met():
    r = generated(seed=9, deform=False)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    a = int(np.argmax(np.abs(s.arc_lengths)))
    target = 1.5 * s.arc_lengths[a]
    t = polycube.solve(r["V"], r["F"], r["seams"], lengths=[(a, target)])
    assert t.arc_lengths[a] == pytest.approx(target, abs=1e-12)
    with pytest.raises(polycube.PolycubeError) as info:
        polycube.solve(r["V"], r["F"], r["seams"], lengths=[(a, 50.0), (a, -50.0)])
    assert info.value.code in ("infeasible_constraints", "invalid_argument")


def test_sign_tolerance_option():
    r = generated(seed=10)
    s = polycube.solve(r["V"], r["F"], r["seams"], sign_tolerance=0.0)
    assert s.valid and s.arcs_turned == [] and s.to_dict()["arcs_turned"] == []
    with pytest.raises(ValueError, match="sign_tolerance"):
        polycube.solve(r["V"], r["F"], r["seams"], sign_tolerance=-1.0)


def test_length_floor_option():
    # The floor (each arc keeps a share of its mesh length; C++ tests show it acting) is a
    # keyword of solve: 0.3 by default, 0 switches it off, a negative share is refused.
    r = generated(seed=10)
    default = polycube.solve(r["V"], r["F"], r["seams"])
    explicit = polycube.solve(r["V"], r["F"], r["seams"], length_floor=0.3)
    off = polycube.solve(r["V"], r["F"], r["seams"], length_floor=0.0)
    assert default.valid and explicit.valid and off.valid
    assert np.array_equal(np.asarray(default.arc_lengths), np.asarray(explicit.arc_lengths))
    # A floor of the whole mesh length (capped by the ends' distance along the arc's axis)
    # lifts the arcs the fit made shorter than that.
    full = polycube.solve(r["V"], r["F"], r["seams"], length_floor=1.0)
    assert full.valid
    assert np.abs(full.arc_lengths).min() > np.abs(off.arc_lengths).min() + 1e-3
    with pytest.raises(ValueError, match="length_floor"):
        polycube.solve(r["V"], r["F"], r["seams"], length_floor=-0.5)


def test_unknown_option_is_a_type_error():
    r = generated(seed=10, deform=False)
    with pytest.raises(TypeError, match="min_lenght"):
        polycube.solve(r["V"], r["F"], r["seams"], min_lenght=0.1)


def test_to_dict_has_the_contract_keys():
    r = generated(seed=11)
    d = polycube.solve(r["V"], r["F"], r["seams"]).to_dict()
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops", "dimension", "energy",
                "valid", "rotation", "scale", "translation", "time_ms"):
        assert key in d


def test_result_is_independent_of_mesh_rotation():
    r = generated(seed=12, genus=1)
    a = polycube.solve(r["V"], r["F"], r["seams"])
    q, _ = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    b = polycube.solve(r["V"] @ q.T, r["F"], r["seams"])
    assert a.energy == pytest.approx(b.energy, rel=1e-6, abs=1e-12)
    assert np.allclose(np.sort(np.abs(a.arc_lengths)), np.sort(np.abs(b.arc_lengths)), atol=1e-7)


def test_inward_mesh_is_reoriented():
    r = generated(seed=6, genus=1)
    F_in = r["F"][:, [0, 2, 1]]
    out, inward = polycube.solve(r["V"], r["F"], r["seams"]), polycube.solve(r["V"], F_in, r["seams"])
    assert inward.reoriented and not out.reoriented
    assert inward.to_dict()["reoriented"] is True
    assert np.array_equal(inward.node_positions, out.node_positions)
    assert polycube.validate(r["V"], F_in, r["seams"])["reoriented"] is True
    # The map's triangles are the outward ones, their UVs in that corner order.
    a, b = out.parameterize(), inward.parameterize()
    assert np.array_equal(a["F"], b["F"]) and np.array_equal(a["uv"], b["uv"])


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_vertices_are_named(value, tmp_path):
    r = generated(seed=7)
    V = r["V"].copy()
    V[11, 2] = value

    def raised(f, *args, **kw):
        with pytest.raises(polycube.PolycubeError) as info:
            f(*args, **kw)
        assert info.value.code == "non_finite_coordinate"
        assert info.value.errors[0]["vertices"] == [11]
        return info.value.message

    raised(polycube.solve, V, r["F"], r["seams"])
    raised(polycube.quad_mesh, V, r["F"], r["seams"])
    assert raised(polycube.quad_quality, r["V"], np.zeros((0, 4), np.int32), V, r["F"]).startswith("V_ref: ")
    raised(polycube.hex_scaled_jacobians, V, np.zeros((0, 8), np.int32))
    # The functions that never raise for bad geometry name it in their errors.
    for res in (polycube.validate(V, r["F"], r["seams"]), polycube.propose(V, r["F"])):
        assert res["errors"][0]["code"] == "non_finite_coordinate"
        assert res["errors"][0]["vertices"] == [11]
    # read_mesh: the file, line and text.
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 %s 0\nf 1 2 3\n" % value)
    with pytest.raises(polycube.PolycubeError) as info:
        polycube.read_mesh(str(tmp_path / "m.obj"))
    assert info.value.errors[0]["vertices"] == [2] and "m.obj:3: vertex 2 " in info.value.message


def test_index_arrays_must_be_integers_within_32_bits():
    r = polycube.random_polycube(seed=41, boxes=2, target_triangles=2000)
    V, F, S = r["V"], r["F"], r["seams"]
    with pytest.raises(TypeError, match="F must be an integer array"):
        polycube.validate(V, F.astype(float) + 0.7, S)
    wrapped = F.astype(np.int64)
    wrapped[0, 0] += 2 ** 32
    with pytest.raises(ValueError, match="beyond 32 bits"):
        polycube.validate(V, wrapped, S)
    assert polycube.validate(V, F.astype(np.uint32), np.zeros((0, 2)))["patches"] == 1
