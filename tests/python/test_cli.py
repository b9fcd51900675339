import json
import subprocess

import numpy as np
import pytest

import polycube

from conftest import generated, write_obj


def run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=120)


def read_obj(path):
    V, polys, lines = [], [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            V.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            polys.append([int(x) - 1 for x in t[1:]])
        elif t[0] == "l":
            lines.append([int(x) - 1 for x in t[1:]])
    return np.array(V), polys, lines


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
    V, polys, lines = read_obj(tmp_path / "cube.obj")
    assert len(V) == r["nodes"] and len(lines) == r["arcs"]
    R, s, t = np.array(j["rotation"]), j["scale"], np.array(j["translation"])
    local = (V - t) @ R / s
    # arcs axis-parallel in the local frame; polygons counter-clockwise from outside
    for u, v in lines:
        assert np.sum(np.abs(local[v] - local[u]) > 1e-9) == 1
    volume = 0.0
    for poly in polys:
        for k in range(1, len(poly) - 1):
            a, b, c = local[poly[0]], local[poly[k]], local[poly[k + 1]]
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
