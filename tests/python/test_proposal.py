"""polycube.propose and `polycube propose` / `--propose`: the generator's graph is recovered,
locked seams stay, bad input is reported, and the CLI writes the seams as `l` elements; the
clean-up fill_small_handles / `--fill-handles`."""
import json
import subprocess

import numpy as np
import pytest

import polycube
from conftest import generated, write_obj


def edge_set(S):
    return {(min(a, b), max(a, b)) for a, b in np.asarray(S).tolist()}


def run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("seed,genus", [(1, 0), (2, 1), (3, 2)])
def test_recovers_generator_graph(seed, genus):
    r = generated(seed=seed, genus=genus, deform=False)
    p = polycube.propose(r["V"], r["F"])
    assert p["valid"], p["errors"]
    assert p["charts"] == r["patches"] and p["corners"] == r["nodes"]
    assert edge_set(p["seams"]) == edge_set(r["seams"])


def test_result_shapes_and_types():
    r = generated(seed=4, genus=1)
    p = polycube.propose(r["V"], r["F"], detail=0.5)
    nf = len(r["F"])
    assert p["seams"].dtype == np.int32 and p["seams"].ndim == 2 and p["seams"].shape[1] == 2
    assert p["labels"].shape == (nf,) and set(np.unique(p["labels"])) <= set(range(6))
    assert p["face_chart"].shape == (nf,) and p["face_chart"].max() + 1 == p["charts"]
    R = np.asarray(p["rotation"])
    assert R.shape == (3, 3) and np.allclose(R @ R.T, np.eye(3))
    assert {"orientation", "labeling", "repair", "arcs"} <= set(p["time_ms"])
    assert p["errors"] == [] and p["valid"]
    v = polycube.validate(r["V"], r["F"], p["seams"])
    assert v["ok"] and v["patches"] == p["charts"]
    assert p["embeds"] and p["embedding_errors"] == []
    assert p["maps"] and p["map_errors"] == [] and p["attempts"] == 1 and p["detail"] == 0.5
    (a,) = p["attempt_log"]
    assert a["detail"] == 0.5 and np.allclose(a["rotation"], R) and a["charts"] == p["charts"]
    assert a["valid"] and a["embeds"] and a["map_checked"] and a["maps"] and a["ms"] > 0
    assert 0 <= a["stretch"] < 0.35
    assert polycube.solve(r["V"], r["F"], p["seams"]).valid


def test_locked_seams_are_kept():
    r = generated(seed=6, genus=0)
    locked = r["seams"][: len(r["seams"]) // 2]
    p = polycube.propose(r["V"], r["F"], locked_seams=locked)
    assert p["valid"]
    assert edge_set(locked) <= edge_set(p["seams"])


def test_given_rotation_is_used():
    r = generated(seed=7, genus=0, deform=False, random_pose=False)
    p = polycube.propose(r["V"], r["F"], rotation=np.eye(3))
    assert np.allclose(p["rotation"], np.eye(3)) and p["valid"]


def test_bad_input():
    r = generated(seed=8, genus=0)
    with pytest.raises(ValueError):
        polycube.propose(r["V"], r["F"], detail=2.0)
    with pytest.raises(ValueError):
        polycube.propose(r["V"], r["F"], attempts=0)
    with pytest.raises(ValueError):
        polycube.propose(r["V"][:, :2], r["F"])
    p = polycube.propose(r["V"], r["F"][:-1])  # open mesh: reported, not raised
    assert not p["valid"] and p["errors"][0]["code"] == "open_mesh"


def test_cli_propose_writes_seams(cli, tmp_path):
    r = generated(seed=9, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], np.zeros((0, 2), int))
    p = run(cli, "propose", tmp_path / "m.obj", "-o", tmp_path / "seams.obj",
            "--json", tmp_path / "p.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "p.json"))
    assert j["valid"] and j["charts"] == r["patches"] and j["corners"] == r["nodes"]
    assert j["embeds"] and j["maps"] and j["attempts"] == 1 and j["detail"] == 0.5
    (a,) = j["attempt_log"]
    assert a["maps"] and a["charts"] == j["charts"] and len(a["rotation"]) == 3
    assert len(polycube.read_mesh(str(tmp_path / "seams.obj"))["seams"]) == j["seams"]
    g = run(cli, "graph", tmp_path / "seams.obj", "--json", tmp_path / "g.json")
    assert g.returncode == 0, g.stderr
    assert json.load(open(tmp_path / "g.json"))["patches"] == r["patches"]


def test_cli_propose_flag_runs_first_without_seams(cli, tmp_path):
    r = generated(seed=10, genus=0)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], np.zeros((0, 2), int))
    p = run(cli, "solve", tmp_path / "m.obj", "--propose", "--json", tmp_path / "s.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "s.json"))
    assert j["patches"] == r["patches"] and j["valid"]
    # Without --propose the seamless mesh is rejected as before.
    q = run(cli, "graph", tmp_path / "m.obj")
    assert q.returncode == 2


def test_detail_reaches_the_solver():
    # A strongly deformed polycube whose bent sides split into more charts at higher detail.
    r = generated(seed=2, genus=0, bend=0.6, noise=0.4, smooth=0.6)
    charts = [polycube.propose(r["V"], r["F"], detail=d)["charts"] for d in (0.0, 0.5, 1.0)]
    assert charts[0] <= charts[1] <= charts[2] and charts[0] < charts[2], charts


@pytest.fixture(scope="module")
def femur_off(cgal_off):
    return cgal_off("femur")


def genus(V, F):
    return (2 - (len(V) - len(F) * 3 // 2 + len(F))) // 2


@pytest.mark.real
def test_fill_small_handles(femur_off):
    m = polycube.read_mesh(str(femur_off))
    r = polycube.fill_small_handles(m["V"], m["F"])
    assert r["filled"] == 2 and r["errors"] == []
    assert genus(m["V"], m["F"]) == 2 and genus(r["V"], r["F"]) == 0
    kept = r["old_vertex"] >= 0
    assert np.array_equal(r["V"][kept], m["V"][r["old_vertex"][kept]])
    assert (~kept).sum() == 4  # one cap centre per side of each cut
    g = generated(seed=11, genus=2)
    same = polycube.fill_small_handles(g["V"], g["F"])  # a polycube's tunnels stay
    assert same["filled"] == 0 and np.array_equal(same["F"], g["F"])
    assert polycube.fill_small_handles(g["V"], g["F"][:-1])["errors"][0]["code"] == "open_mesh"
    with pytest.raises(ValueError):
        polycube.fill_small_handles(m["V"], m["F"], max_area=0.0)


@pytest.mark.real
def test_cli_fill_handles(cli, femur_off, tmp_path):
    p = run(cli, "propose", femur_off, "--fill-handles", "--attempts", "1",
            "-o", tmp_path / "filled.obj", "--json", tmp_path / "p.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "p.json"))
    assert j["filled_handles"] == 2 and j["valid"]
    faces = len(polycube.read_mesh(str(tmp_path / "filled.obj"))["F"])
    m = polycube.read_mesh(str(femur_off))
    assert faces == len(polycube.fill_small_handles(m["V"], m["F"])["F"])
    # Seams would lose their vertex ids: refused with the error's code.
    r = generated(seed=12, genus=0)
    write_obj(tmp_path / "s.obj", r["V"], r["F"], r["seams"])
    q = run(cli, "graph", tmp_path / "s.obj", "--fill-handles", "--json", tmp_path / "q.json")
    assert q.returncode == 2
    assert json.load(open(tmp_path / "q.json"))["errors"][0]["code"] == "invalid_argument"


def distinct(calls):
    """The progress calls after each attempt: a callback that can cancel is also asked while
    an attempt runs, with the attempts done so far (0 before the first)."""
    return [c for i, c in enumerate(calls) if c[0] > 0 and (i == 0 or c[0] != calls[i - 1][0])]


def test_progress_is_called_after_each_attempt():
    r = generated(seed=13, genus=0)
    calls = []
    p = polycube.propose(r["V"], r["F"], progress=lambda done, total: calls.append((done, total)))
    assert distinct(calls) == [(k + 1, 9) for k in range(p["attempts"])] and p["valid"]

    def fails(done, total):
        raise RuntimeError("stop %d" % done)
    # Its first call: after the first attempt, or while it runs (asked every 0.1 s: a loaded
    # machine takes longer than that).
    with pytest.raises(RuntimeError, match="stop [01]"):
        polycube.propose(r["V"], r["F"], progress=fails)


def test_parallel_attempts_give_the_sequential_result():
    # Without repair rounds no layout is checked to embed, so all 9 attempts of the first
    # ladder run, and as some layouts are valid, the 12 of the second; their layouts, built
    # ahead in parallel, come back in order, as one at a time. Progress counts to 9, then to 21.
    r = generated(seed=13, genus=1)
    calls = []
    a = polycube.propose(r["V"], r["F"], max_rounds=0, parallel=False)
    b = polycube.propose(r["V"], r["F"], max_rounds=0, progress=lambda *c: calls.append(c))
    assert a["attempts"] == b["attempts"] == 21
    assert distinct(calls) == [(k, 9) for k in range(1, 10)] + [(k, 21) for k in range(10, 22)]
    assert [x["detail"] for x in a["attempt_log"][9:]] == [0.7] * 6 + [0.9] * 6
    assert len({x["valid"] for x in a["attempt_log"]}) == 2  # valid and invalid layouts
    for x, y in zip(a["attempt_log"], b["attempt_log"]):
        assert (x["detail"], x["charts"], x["valid"]) == (y["detail"], y["charts"], y["valid"])
        assert np.allclose(x["rotation"], y["rotation"])
    assert np.array_equal(a["seams"], b["seams"]) and np.array_equal(a["labels"], b["labels"])


@pytest.mark.real
def test_cli_names_handles_that_may_keep_a_layout_from_going_through(cli, cgal_off, tmp_path):
    # In its first 9 attempts elephant's valid layout embeds nowhere round its curled tail and
    # trunk: the JSON names both handles and the area that fills them; filled at that area, the
    # layout goes through to quads, and any quads still folded are counted and warned about.
    elephant = cgal_off("elephant")
    p = run(cli, "propose", elephant, "--attempts", "9", "--json", tmp_path / "p.json")
    assert p.returncode == 0, p.stderr
    j = json.load(open(tmp_path / "p.json"))
    assert j["valid"] and not j["maps"]
    assert len(j["small_handles"]) == 2 and j["fill_area"] == pytest.approx(0.05)
    q = run(cli, "quads", elephant, "--fill-handles", "--handle-area", str(j["fill_area"]),
            "--propose", "--json", tmp_path / "q.json")
    assert q.returncode == 0, q.stderr
    k = json.load(open(tmp_path / "q.json"))
    assert k["filled_handles"] == 2 and k["quads"]["faces"] > 0
    assert (k["quads"]["inverted"] > 0) == ("warning" in q.stderr)
    for bad in ("0", "1.5", "x"):  # outside (0, 1]: one line naming the option, exit 2
        b = run(cli, "propose", elephant, "--fill-handles", "--handle-area", bad)
        assert b.returncode == 2 and "--handle-area" in b.stderr and repr(bad) in b.stderr


@pytest.mark.real
def test_propose_names_small_handles_only_when_it_does_not_go_through(cgal_off):
    m = polycube.read_mesh(str(cgal_off("elephant")))
    p = polycube.propose(m["V"], m["F"], attempts=3)
    assert p["valid"] and not p["maps"] and p["fill_area"] == pytest.approx(0.05)
    named = [e for e in p["embedding_errors"] + p["map_errors"] if e["code"] == "patch_with_handle"]
    assert [sorted(e["faces"]) for e in named] == [sorted(h) for h in p["small_handles"]]
    assert polycube.fill_small_handles(m["V"], m["F"], max_area=p["fill_area"])["filled"] == 2
    g = generated(seed=11, genus=2)
    q = polycube.propose(g["V"], g["F"])
    assert q["maps"] and q["small_handles"] == [] and q["fill_area"] == 0
