# polycube batch on a LocalCluster of 2 worker processes (one cluster for the module): six
# small meshes in OBJ, OFF, PLY and STL through every step, an open one (failed, the batch goes
# on), one with a 1 s timeout (timed out), one whose worker is killed mid-task (retried, then
# done), and two more: one whose step crashes twice, one over its memory limit (both failed);
# the outputs against the single-mesh CLI's; --resume after an interrupted run; the tables and
# the report.

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import meshio
import numpy as np
import pyarrow.parquet as pq
import pytest
from dask.distributed import Client   # .ci/requirements.txt installs dask[distributed]

from conftest import ROOT, generated, write_obj
from polycube import batch
from polycube.batch import results

EXAMPLE = ROOT / "examples" / "example.obj"
OPTIONS = dict(faces=400, cells=120)   # small grids: the batch, not the mesher, is under test


def write_off(path, V, F):
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(V), len(F)))
        f.writelines("%.17g %.17g %.17g\n" % tuple(v) for v in V)
        f.writelines("3 %d %d %d\n" % tuple(t) for t in F)


@pytest.fixture(scope="module")
def client():
    with batch.local_cluster(2, dashboard_address=":0") as cluster, Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    """Six meshes and the manifest naming them with their own options."""
    d = tmp_path_factory.mktemp("meshes")
    shutil.copy(EXAMPLE, d / "example.obj")                      # seams given: no propose
    g = generated(seed=31, target_triangles=1500)
    meshio.write(d / "ply_part.ply", meshio.Mesh(g["V"], [("triangle", g["F"])]), binary=True)
    g = generated(seed=32, genus=1, target_triangles=1500)
    meshio.write(d / "stl_part.stl", meshio.Mesh(g["V"], [("triangle", g["F"])]), binary=True)
    g = generated(seed=33, target_triangles=1500)
    write_obj(d / "open.obj", g["V"], g["F"][3:], np.zeros((0, 2), int))   # three triangles gone
    g = generated(seed=34, target_triangles=3000)
    write_off(d / "slow.off", g["V"], g["F"])
    g = generated(seed=35, genus=1, boxes=3, target_triangles=15000)
    write_off(d / "big.off", g["V"], g["F"])
    (d / "manifest.txt").write_text(
        "# the example carries its seams\n"
        "example.obj --steps solve,param,quads,hex\n"
        "ply_part.ply --hex-format vtk\nstl_part.stl\nopen.obj\n"
        "slow.off --timeout 1\n"
        "big.off --steps propose,solve   # its worker is killed\n"
        "big.off --name crash --steps propose   # its CLI dies of SIGSEGV, twice\n"
        "slow.off --name memory --memory-limit 0.1\n")
    return d


def cli_children(marker):
    """(pid, parent pid) of the CLI processes whose command line names marker."""
    found = []
    for p in Path("/proc").iterdir():
        try:
            cmd = (p / "cmdline").read_bytes().split(b"\0")
            if cmd and cmd[0].endswith(b"polycube") and any(marker.encode() in a for a in cmd):
                found.append((int(p.name), int((p / "stat").read_text().rsplit(")", 1)[1].split()[1])))
        except (OSError, ValueError, IndexError):
            pass
    return found


def kill(marker, times, worker, killed, stop):
    """Kills, as soon as it is seen, the CLI process working on marker (SIGSEGV: a crash) or its
    Dask worker process (SIGKILL), `times` different ones."""
    while not stop.is_set() and len(killed) < times:
        for pid, parent in cli_children(marker):
            target = parent if worker else pid
            if target in killed or target == os.getpid():
                continue
            if worker and b"python" not in Path("/proc/%d/cmdline" % parent).read_bytes():
                continue
            os.kill(target, signal.SIGKILL if worker else signal.SIGSEGV)
            killed.append(target)
        time.sleep(0.01)


@pytest.fixture(scope="module")
def run(client, meshes, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("batch")
    killed, stop = {"big": [], "crash": []}, threading.Event()
    killers = [threading.Thread(target=kill, args=("/.partial/%s." % name, times, worker, killed[name], stop))
               for name, times, worker in (("big", 1, True), ("crash", 2, False))]
    for k in killers:
        k.start()
    try:
        b = batch.run([meshes / "manifest.txt"], out, client=client, cli=cli, **OPTIONS)
    finally:
        stop.set()
        for k in killers:
            k.join()
    return b, killed


def test_each_mesh_recorded_with_its_outcome(run):
    b, killed = run
    rows = {r["name"]: r for r in b.rows}
    assert [r["name"] for r in b.rows] == ["example", "ply_part", "stl_part", "open", "slow", "big",
                                           "crash", "memory"]
    assert b.status() == {"example": "done", "ply_part": "done", "stl_part": "done",
                          "open": "failed", "slow": "timed_out", "big": "done",
                          "crash": "failed", "memory": "failed"}
    assert rows["open"]["stopped_at"] == "propose" and rows["open"]["error_code"] == "open_mesh"
    assert "open_mesh" in rows["open"]["reason"]
    assert rows["slow"]["stopped_at"] in batch.STEPS and "timed out after 1 s" in rows["slow"]["reason"]
    assert rows["slow"]["seconds"] < 30   # killed at its limit, not run to the end
    # The killed worker's mesh ran again, once, and its lost attempt left nothing behind; a
    # step that crashed twice is a failure with the signal, after its one retry.
    assert len(killed["big"]) == 1 and rows["big"]["attempts"] == 2
    assert len(killed["crash"]) == 2 and rows["crash"]["attempts"] == 2
    assert (rows["crash"]["stopped_at"], rows["crash"]["reason"]) == ("propose", "crashed: SIGSEGV")
    assert rows["memory"]["error_code"] == "memory_limit" and "0.1 GB" in rows["memory"]["reason"]
    assert all(r["attempts"] == 1 for n, r in rows.items() if n not in ("big", "crash"))
    assert not list((b.out / ".partial").iterdir())
    # Counts from the meshes: the readers (PLY, STL through meshio) kept every triangle.
    ply, stl = generated(seed=31, target_triangles=1500), generated(seed=32, genus=1, target_triangles=1500)
    assert (rows["ply_part"]["triangles"], rows["ply_part"]["vertices"]) == (len(ply["F"]), len(ply["V"]))
    assert (rows["stl_part"]["triangles"], rows["stl_part"]["vertices"]) == (len(stl["F"]), len(stl["V"]))
    assert rows["example"]["genus"] == 1 and rows["example"]["patches"] == 21
    assert rows["stl_part"]["genus"] == 1 and rows["big"]["genus"] == 1
    for r in (rows["example"], rows["ply_part"], rows["stl_part"]):
        assert r["polycube_valid"] and r["quads"] > 0 and r["hexes"] > 0
        assert r["hex_inverted"] == 0 and r["param_inverted"] == 0
        assert sum(r["hex_histogram"]) == r["hexes"]


def test_outputs_per_mesh(run):
    b = run[0]
    d = b.out / "stl_part"
    for f in ("seams.obj", "polycube.obj", "polycube_mesh.obj", "quads.obj", "hex.mesh",
              "propose.json", "solve.json", "param.json", "quads.json", "hex.json", "result.json",
              "log.txt"):
        assert (d / f).is_file(), f
    assert json.loads((d / "result.json").read_text())["status"] == "done"
    assert (b.out / "ply_part" / "hex.vtk").read_text().startswith("# vtk DataFile")
    assert not (b.out / "ply_part" / "hex.mesh").exists()
    assert not (b.out / "example" / "seams.obj").exists()   # no propose step for it
    assert not (b.out / "big" / "quads.obj").exists()       # its steps: propose, solve


def test_identical_to_the_single_mesh_cli(run, cli, tmp_path):
    """The same options through the CLI by hand give the same files, byte for byte."""
    b = run[0]

    def cli_run(*args):
        p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr

    d = b.out / "example"
    cli_run("solve", EXAMPLE, "-o", tmp_path / "polycube.obj")
    cli_run("param", EXAMPLE, "-o", tmp_path / "polycube_mesh.obj")
    cli_run("quads", EXAMPLE, "--faces", OPTIONS["faces"], "-o", tmp_path / "quads.obj")
    cli_run("hex", EXAMPLE, "--cells", OPTIONS["cells"], "-o", tmp_path / "hex.mesh")
    for f in ("polycube.obj", "polycube_mesh.obj", "quads.obj", "hex.mesh"):
        assert (tmp_path / f).read_bytes() == (d / f).read_bytes(), f
    # A proposed layout: the one-command CLI (--propose) on the mesh the batch read from PLY.
    d = b.out / "ply_part"
    cli_run("quads", d / "input.obj", "--propose", "--faces", OPTIONS["faces"], "-o", tmp_path / "q.obj")
    assert (tmp_path / "q.obj").read_bytes() == (d / "quads.obj").read_bytes()


def test_tables(run):
    b = run[0]
    table = pq.read_table(b.out / "results.parquet").to_pylist()
    assert [c for c, _ in results.COLUMNS] == pq.read_schema(b.out / "results.parquet").names
    assert [(r["name"], r["status"]) for r in table] == [(r["name"], r["status"]) for r in b.rows]
    import csv
    with open(b.out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["name"], r["status"], r["stopped_at"]) for r in rows] == \
        [(r["name"], r["status"], r["stopped_at"]) for r in b.rows]
    example = next(r for r in rows if r["name"] == "example")
    assert list(map(int, example["hex_histogram"].split())) == next(
        r for r in table if r["name"] == "example")["hex_histogram"]


def png_size(path):
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_report_with_thumbnails_and_histogram(run):
    b = run[0]
    page = (b.out / "report.html").read_text()
    assert page.count("<tr class=") == len(b.rows)
    assert "Thumbnails unavailable" not in page and "<svg" in page
    for name in ("example", "ply_part", "stl_part"):
        for png in ("polycube.png", "quads.png"):
            assert png_size(b.out / name / png) == (200, 200)
            assert 'src="%s/%s"' % (name, png) in page
    from PIL import Image
    colours = Image.open(b.out / "example" / "polycube.png").convert("RGB").getcolors(1 << 16)
    assert colours and len(colours) > 20   # a shaded polycube, not a blank frame
    assert not (b.out / "open" / "polycube.png").exists()


def test_report_says_when_blender_is_missing(run, tmp_path):
    """Without bpy in the renderer's Python the report is still written, and says why it has no
    pictures."""
    python = shutil.which("python3", path="/usr/bin")
    if not python or subprocess.run([python, "-c", "import bpy"], capture_output=True).returncode == 0:
        pytest.skip("needs a Python without bpy")
    b = run[0]
    row = next(r for r in b.rows if r["name"] == "example")
    (tmp_path / "example").mkdir()
    shutil.copy(b.out / "example" / "polycube.obj", tmp_path / "example")
    from polycube.batch import report
    page = report.write(tmp_path, [row], python=python).read_text()
    assert "Thumbnails unavailable: the renderer failed" in page and "bpy" in page
    assert "<img" not in page


def test_resume_after_an_interrupted_run(client, cli, tmp_path):
    """`polycube batch` stopped by Ctrl-C after its first mesh; --resume does the rest, and none
    of the meshes finished before again."""
    names = ["m%d" % i for i in range(6)]
    for i, n in enumerate(names):
        g = generated(seed=40 + i, target_triangles=3000)
        write_off(tmp_path / (n + ".off"), g["V"], g["F"])
    out = tmp_path / "out"
    env = dict(os.environ, POLYCUBE_PYTHON=sys.executable)
    p = subprocess.Popen([cli, "batch", str(tmp_path), "--out", str(out), "--workers", "1",
                          "--steps", "propose,solve", "--no-report"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 120
    while not list(out.glob("*/result.json")) and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "dashboard http" in err and "--resume" in err
    before = {d.name: (d / "result.json").read_bytes() for d in out.iterdir() if (d / "result.json").exists()}
    assert 1 <= len(before) < len(names), before.keys()
    b = batch.run([tmp_path], out, steps="propose,solve", client=client, cli=cli, resume=True,
                  report=False)
    assert sorted(b.skipped) == sorted(before)
    assert b.status() == {n: "done" for n in names}
    for n, text in before.items():   # not done twice
        assert (out / n / "result.json").read_bytes() == text
    assert not list((out / ".partial").iterdir())
    assert [r["name"] for r in pq.read_table(out / "results.parquet").to_pylist()] == names
    # Different options are another result: nothing is skipped.
    again = batch.run([tmp_path / "m0.off"], out, steps="propose", client=client, cli=cli,
                      resume=True, report=False)
    assert again.skipped == [] and again.status() == {"m0": "done"}


def test_inputs_and_options_refused(meshes, tmp_path):
    with pytest.raises(ValueError, match="steps"):
        batch.Options(steps="propose,mesh")
    with pytest.raises(ValueError, match="faces or size"):
        batch.Options(faces=10, size=0.1)
    with pytest.raises(ValueError, match="timeout"):
        batch.Options(timeout=0)
    (tmp_path / "bad.txt").write_text("a.obj --faces many\n")
    with pytest.raises(ValueError, match="bad.txt:1"):
        batch.collect([tmp_path / "bad.txt"], batch.Options())
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no meshes"):
        batch.collect([tmp_path / "empty"], batch.Options())
    with pytest.raises(FileNotFoundError):
        batch.collect([tmp_path / "nothing_here"], batch.Options())
    # Repeated stems get their own folders; a manifest's options replace the run's.
    jobs = batch.collect([meshes / "slow.off", meshes / "slow.off", meshes / "manifest.txt"],
                         batch.Options(faces=100))
    assert [j.name for j in jobs[:3]] == ["slow", "slow-2", "example"]
    slow = next(j for j in jobs if j.name == "slow-3")
    assert slow.options.timeout == 1 and slow.options.faces == 100
    assert jobs[2].options.steps == ("solve", "param", "quads", "hex")


def test_cli_batch_without_its_python_says_so(cli, tmp_path):
    p = subprocess.run([cli, "batch", str(EXAMPLE), "--out", str(tmp_path)], capture_output=True,
                       text=True, env=dict(os.environ, POLYCUBE_PYTHON=str(tmp_path / "no-python")))
    assert p.returncode == 1 and "POLYCUBE_PYTHON" in p.stderr and "no-python" in p.stderr
