import json
import os
import pty
import re
import subprocess

import numpy as np
import pytest

import polycube

from conftest import generated, write_obj


def run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=120)


def test_graph_counts(cli, tmp_path):
    r = generated(seed=21, genus=2)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = run(cli, "graph", tmp_path / "m.obj", "--json", tmp_path / "g.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "g.json"))
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops"):
        assert j[key] == r[key]
    assert j["dimension"] == r["patches"] - 3 and j["errors"] == []


def test_solve_writes_polycube_in_mesh_frame(cli, tmp_path):
    r = generated(seed=22, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], np.zeros((0, 2), int))
    np.savetxt(tmp_path / "seams.txt", r["seams"], fmt="%d")
    p = run(cli, "solve", tmp_path / "m.obj", "--seams", tmp_path / "seams.txt",
            "-o", tmp_path / "cube.obj", "--json", tmp_path / "s.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "s.json"))
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops", "dimension", "energy",
                "valid", "rotation", "scale", "translation", "errors", "time_ms"):
        assert key in j
    assert j["valid"]
    assert j["gauss_bonnet"] and j["curvature_sum_half_pi"] == 4 * (2 - 2 * r["genus"])
    assert j["predetermined_curvature_mismatches"] == 0
    cube = polycube.read_mesh(str(tmp_path / "cube.obj"))   # polygons fanned from their first corner
    V, lines = cube["V"], cube["seams"]
    assert len(V) == r["nodes"] and len(lines) == r["arcs"]
    R, s, t = np.array(j["rotation"]), j["scale"], np.array(j["translation"])
    local = (V - t) @ R / s
    # arcs axis-parallel in the local frame; polygons counter-clockwise from outside
    for u, v in lines:
        assert np.sum(np.abs(local[v] - local[u]) > 1e-9) == 1
    volume = 0.0
    for a, b, c in local[cube["F"]]:
        volume += np.dot(a, np.cross(b, c)) / 6
    assert volume > 0


def test_invalid_input_exits_2_with_structured_errors(cli, tmp_path):
    r = generated(seed=23)
    write_obj(tmp_path / "m.obj", r["V"], r["F"][1:], r["seams"])
    p = run(cli, "solve", tmp_path / "m.obj", "--json", tmp_path / "e.json")
    assert p.returncode == 2
    assert "open_mesh" in p.stderr
    j = json.load(open(tmp_path / "e.json"))
    assert j["errors"][0]["code"] == "open_mesh" and j["errors"][0]["edges"]


def test_usage_and_unreadable_file(cli, tmp_path):
    assert run(cli).returncode == 2
    assert run(cli, "frobnicate", "x.obj").returncode == 2
    (tmp_path / "bad.obj").write_text("v 0 0\n")
    p = run(cli, "graph", tmp_path / "bad.obj")
    assert p.returncode == 1 and "bad.obj:1" in p.stderr


def write_off(path, V, F):
    with open(path, "w") as f:
        f.write("OFF\n# written by the test\n%d %d 0\n" % (len(V), len(F)))
        f.writelines("%.17g %.17g %.17g\n" % tuple(v) for v in V)
        f.writelines("3 %d %d %d\n" % tuple(t) for t in F)


def test_off_meshes_are_read(cli, tmp_path):
    r = generated(seed=24, genus=1)
    write_off(tmp_path / "m.off", r["V"], r["F"])
    m = polycube.read_mesh(str(tmp_path / "m.off"))
    assert np.array_equal(m["F"], r["F"]) and np.allclose(m["V"], r["V"], rtol=0, atol=0)
    assert m["seams"].shape == (0, 2)
    # OFF has no seams: the CLI proposes them, then solves.
    p = run(cli, "solve", tmp_path / "m.off", "--propose", "--json", tmp_path / "s.json")
    assert p.returncode == 0, p.stderr
    assert json.load(open(tmp_path / "s.json"))["patches"] == r["patches"]
    (tmp_path / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
    q = run(cli, "graph", tmp_path / "bad.off")
    assert q.returncode == 1 and "bad.off:6" in q.stderr and "out of range" in q.stderr
    with pytest.raises(ValueError, match="out of range"):
        polycube.read_mesh(str(tmp_path / "bad.off"))


def test_inward_mesh_is_reoriented_and_reported(cli, tmp_path):
    r = generated(seed=25, genus=1)
    write_obj(tmp_path / "out.obj", r["V"], r["F"], r["seams"])
    write_obj(tmp_path / "in.obj", r["V"], r["F"][:, [0, 2, 1]], r["seams"])
    before = (tmp_path / "in.obj").read_bytes()
    runs = {}
    for name in ("out", "in"):
        p = run(cli, "param", tmp_path / f"{name}.obj", "-o", tmp_path / f"{name}_param.obj",
                "--json", tmp_path / f"{name}.json")
        assert p.returncode == 0, p.stderr
        runs[name] = (p, json.load(open(tmp_path / f"{name}.json")))
    (p_out, j_out), (p_in, j_in) = runs["out"], runs["in"]
    assert j_in["reoriented"] is True and j_out["reoriented"] is False
    assert "faced inward" in p_in.stderr and "faced inward" not in p_out.stderr
    for key in ("nodes", "arcs", "patches", "rotation", "translation", "scale", "parameterization"):
        if key == "parameterization":
            j_in[key].pop("time_ms"), j_out[key].pop("time_ms")
        assert j_in[key] == j_out[key], key
    # The polycube mesh written has the outward triangles, as for the outward input.
    a, b = (polycube.read_mesh(str(tmp_path / f"{name}_param.obj")) for name in ("in", "out"))
    assert np.array_equal(a["F"], b["F"]) and np.array_equal(a["V"], b["V"])
    assert (tmp_path / "in.obj").read_bytes() == before


@pytest.mark.parametrize("text, suffix", [("nan", "obj"), ("inf", "obj"), ("1e400", "obj"),
                                          ("-inf", "off"), ("1e400", "off")])
def test_non_finite_coordinate_exits_2_naming_the_vertex(cli, tmp_path, text, suffix):
    r = generated(seed=26)
    path = tmp_path / f"m.{suffix}"
    if suffix == "obj":
        write_obj(path, r["V"], r["F"], r["seams"])
    else:
        write_off(path, r["V"], r["F"])
    lines = path.read_text().split("\n")
    first = 0 if suffix == "obj" else 3  # OFF: header, comment, counts
    lines[first + 4] = ("v 1 %s 2" if suffix == "obj" else "1 %s 2") % text
    path.write_text("\n".join(lines))
    p = run(cli, "solve", path, "--json", tmp_path / "e.json")
    assert p.returncode == 2, p.stderr
    line = first + 5
    assert f"m.{suffix}:{line}: vertex 4 " in p.stderr and f"'{text}'" in p.stderr
    j = json.load(open(tmp_path / "e.json"))
    assert [e["code"] for e in j["errors"]] == ["non_finite_coordinate"]
    assert j["errors"][0]["vertices"] == [4]


def test_mixed_orientation_names_the_flipped_faces(cli, tmp_path):
    r = generated(seed=27)
    F = r["F"].copy()
    F[[7, 40]] = F[[7, 40]][:, [0, 2, 1]]
    write_obj(tmp_path / "m.obj", r["V"], F, r["seams"])
    p = run(cli, "graph", tmp_path / "m.obj", "--json", tmp_path / "e.json")
    assert p.returncode == 2
    assert "inconsistent_orientation" in p.stderr and "triangles 7, 40" in p.stderr
    e = json.load(open(tmp_path / "e.json"))["errors"][0]
    assert e["code"] == "inconsistent_orientation" and e["faces"] == [7, 40]
    assert len(e["edges"]) == 6


def test_two_volumes_touching_at_a_vertex_name_it(cli, tmp_path):
    # A box and its point reflection through one of its corners share that vertex alone.
    r = polycube.random_polycube(seed=3, boxes=0, face_with_hole=False, target_triangles=500)
    V, F, glue = r["V"], r["F"], int(r["corner_vertices"][0])
    n = len(V)
    V2 = 2 * V[glue] - V
    F2 = np.where(F == glue, glue - n, F)[:, ::-1] + n  # reflected: reverse the winding
    write_obj(tmp_path / "m.obj", np.vstack([V, V2]), np.vstack([F, F2]), np.zeros((0, 2), int))
    p = run(cli, "graph", tmp_path / "m.obj", "--json", tmp_path / "e.json")
    assert p.returncode == 2
    e = json.load(open(tmp_path / "e.json"))["errors"][0]
    assert e["code"] == "non_manifold_vertex" and e["vertices"] == [glue]
    assert f": {glue}" in e["message"] and "non_manifold_vertex" in p.stderr


def test_outputs_never_overwrite_inputs(cli, tmp_path):
    r = generated(seed=31)
    mesh = tmp_path / "m.obj"
    write_obj(mesh, r["V"], r["F"], r["seams"])
    np.savetxt(tmp_path / "s.txt", r["seams"], fmt="%d")
    (tmp_path / "link.obj").symlink_to(mesh)
    before = mesh.read_bytes(), (tmp_path / "s.txt").read_bytes()
    for cmd in ("solve", "param", "quads", "propose"):
        for args in (["-o", mesh], ["-o", tmp_path / "link.obj"], ["--json", mesh],
                     ["--seams", tmp_path / "s.txt", "-o", tmp_path / "s.txt"],
                     ["-o", tmp_path / "same", "--json", tmp_path / "same"]):
            p = run(cli, cmd, mesh, *args)
            assert p.returncode == 1 and "would overwrite" in p.stderr, (cmd, args, p.stderr)
    assert (mesh.read_bytes(), (tmp_path / "s.txt").read_bytes()) == before
    assert not (tmp_path / "same").exists()


@pytest.mark.parametrize("option,value", [
    ("--faces", "1e9"), ("--faces", "12abc"), ("--attempts", "0"), ("--detail", "nan"),
    ("--detail", "1.5"), ("--size", "1e308"), ("--size", "-1"), ("--min-length", "inf"),
    ("--min-length", "1e308"), ("--length-floor", "nan"), ("--level", "9"), ("--cells", "0"),
    ("--creases", "-1"), ("--creases", "180")])
def test_option_values_are_read_whole_and_in_range(cli, tmp_path, option, value):
    r = generated(seed=32)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = run(cli, "quads", tmp_path / "m.obj", option, value)
    assert p.returncode == 2, p.stderr
    assert option in p.stderr and value in p.stderr


@pytest.mark.parametrize("cmd,args", [
    ("quads", ["--size", "1e-5"]), ("quads", ["--faces", "1000000000"]),
    ("quads", ["--level", "8"]), ("hex", ["--cells", "1000000000"])])
def test_grids_too_large_are_refused_before_any_is_built(cli, tmp_path, cmd, args):
    r = generated(seed=33)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = run(cli, cmd, tmp_path / "m.obj", *args, "--json", tmp_path / "e.json")
    assert p.returncode == 2, p.stderr
    j = json.load(open(tmp_path / "e.json"))
    assert j["errors"][0]["code"] == "invalid_argument"
    assert "max_" in j["errors"][0]["message"]


def test_coordinates_out_of_range_are_named_and_loose_vertices_ignored(cli, tmp_path):
    r = generated(seed=34)
    # Any finite scale is fine; an extent beyond double's range is not.
    centred = r["V"] - r["V"].mean(axis=0)
    write_obj(tmp_path / "huge.obj", centred / np.abs(centred).max() * 1.7e308, r["F"], r["seams"])
    write_obj(tmp_path / "big.obj", r["V"] * 1e100, r["F"], r["seams"])
    for cmd in ("graph", "solve", "quads", "hex", "propose"):
        p = run(cli, cmd, tmp_path / "huge.obj", "--json", tmp_path / "e.json")
        assert p.returncode == 2, (cmd, p.stderr)
        assert json.load(open(tmp_path / "e.json"))["errors"][0]["code"] == "coordinate_range"
        assert "beyond double's range" in p.stderr
    p = run(cli, "solve", tmp_path / "big.obj", "--json", tmp_path / "s.json")
    assert p.returncode == 0 and json.load(open(tmp_path / "s.json"))["valid"], p.stderr
    # Loose vertices are ignored and counted: the same quads as without them.
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    write_obj(tmp_path / "loose.obj", np.vstack([r["V"], [[50.0, 50.0, 50.0]]]), r["F"], r["seams"])
    figures = []
    for name in ("m", "loose"):
        p = run(cli, "quads", tmp_path / (name + ".obj"), "--json", tmp_path / "q.json")
        assert p.returncode == 0, p.stderr
        j = json.load(open(tmp_path / "q.json"))
        figures.append((j["unreferenced_vertices"], j["genus"], j["quads"]["faces"]))
    assert figures[1] == (1,) + figures[0][1:] and figures[0][0] == 0
    assert "1 vertex(es) in no triangle were ignored" in p.stderr


def test_unwritable_json_and_directory_input_exit_1(cli, tmp_path):
    r = generated(seed=35)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = run(cli, "graph", tmp_path / "m.obj", "--json", tmp_path / "no" / "g.json")
    assert p.returncode == 1 and "cannot write" in p.stderr
    p = run(cli, "graph", tmp_path)
    assert p.returncode == 1 and "is a directory" in p.stderr


def test_indices_beyond_32_bits_are_refused_not_wrapped(cli, tmp_path):
    r = generated(seed=36)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], np.zeros((0, 2), int))
    seams = r["seams"].astype(np.int64)
    seams[0, 1] += 2 ** 32
    np.savetxt(tmp_path / "s.txt", seams, fmt="%d")
    p = run(cli, "graph", tmp_path / "m.obj", "--seams", tmp_path / "s.txt")
    assert p.returncode == 1 and "s.txt:1" in p.stderr


def test_cli_json_and_python_dicts_name_the_same_figures(cli, tmp_path):
    # One serialization in the core: each result's figures under the same keys, the same values.
    r = generated(seed=78, genus=1)
    path = tmp_path / "m.obj"
    write_obj(path, r["V"], r["F"], r["seams"])
    m = polycube.read_mesh(str(path))
    s = polycube.solve(m["V"], m["F"], m["seams"])
    for cmd, key, res in (("param", "parameterization", s.parameterize()),
                          ("quads", "quads", s.quad_mesh()), ("hex", "hex", s.hex_mesh())):
        out = tmp_path / (cmd + ".json")
        assert run(cli, cmd, str(path), "--json", str(out)).returncode == 0
        figures = json.loads(out.read_text())[key]
        assert set(figures) <= set(res), set(figures) - set(res)
        for k, v in figures.items():
            if k == "initial_folds":                    # per patch in Python, their sum in JSON
                assert int(np.sum(res[k])) == v
            elif k != "time_ms":
                assert res[k] == v, (cmd, k)


def test_progress_bar_only_on_a_terminal(cli, tmp_path):
    r = generated(seed=37)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = run(cli, "quads", tmp_path / "m.obj", "-o", tmp_path / "q.obj")
    assert p.returncode == 0 and p.stderr == ""           # not a terminal: silent
    main, child = pty.openpty()
    proc = subprocess.Popen([cli, "quads", str(tmp_path / "m.obj"), "-o", str(tmp_path / "q2.obj")],
                            stdout=subprocess.DEVNULL, stderr=child)
    os.close(child)
    shown = b""
    while True:
        try:
            chunk = os.read(main, 4096)
        except OSError:   # EIO: the child has gone
            break
        if not chunk:
            break
        shown += chunk
    os.close(main)
    assert proc.wait(timeout=120) == 0
    text = shown.decode()
    # The stage and its fraction, redrawn in place, every stage reported, cleared at the end.
    fractions = re.findall(r"\r\x1b\[Kquads \[([#.]{30})\] (\d)/7 ", text)
    assert [int(k) for _, k in fractions][-1] == 7 and {int(k) for _, k in fractions} >= set(range(1, 8))
    assert all(bar.count("#") == 30 * int(k) // 7 for bar, k in fractions)
    assert text.endswith("\r\x1b[K") and (tmp_path / "q2.obj").read_bytes() == (tmp_path / "q.obj").read_bytes()
