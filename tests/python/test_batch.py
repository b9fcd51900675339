# polycube batch on a LocalCluster of 2 worker processes (one cluster for the module): six
# small meshes in OBJ, OFF, PLY and STL through every step, an open one (failed, the batch goes
# on), one with a 1 s timeout (timed out), one whose worker is killed mid-task (retried, then
# done), and two more: one whose step crashes twice, one over its memory limit (both failed);
# the outputs against the single-mesh CLI's; --resume after an interrupted run; the tables and
# the report. Then, each in a cluster of its own: a mesh whose worker is killed twice (failed,
# the batch goes on), a finished mesh whose worker dies before its row is fetched (computed
# again, not failed), and a real cluster (`dask scheduler`, `dask worker`) giving the
# LocalCluster's results.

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
    g = generated(seed=34, genus=1, boxes=3, target_triangles=40000)   # over 1 s on any machine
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
    Dask worker process (SIGKILL), `times` different ones. marker is a path under this run's
    output folder, so no other run's processes are touched."""
    while not stop.is_set() and len(killed) < times:
        for pid, parent in cli_children(marker):
            target = parent if worker else pid
            if target in killed or target == os.getpid():
                continue
            try:   # either may have ended since /proc was read: seen again on the next pass
                if worker and b"python" not in Path("/proc/%d/cmdline" % parent).read_bytes():
                    continue
                os.kill(target, signal.SIGKILL if worker else signal.SIGSEGV)
            except OSError:
                continue
            killed.append(target)
        time.sleep(0.01)


@pytest.fixture(scope="module")
def run(client, meshes, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("batch")
    killed, stop = {"big": [], "crash": []}, threading.Event()
    killers = [threading.Thread(target=kill, args=("%s/.partial/%s." % (out, name), times, worker,
                                                   killed[name], stop))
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
    row, quads, hexes = (json.loads((d / f).read_text()) for f in ("result.json", "quads.json", "hex.json"))
    assert (row["quads_folded"], row["hex_boundary_folded"]) == \
        (quads["quads"]["folded"], hexes["hex"]["boundary_folded"])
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
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                         # As from a terminal: a suite started in the background (`cmd &`)
                         # ignores SIGINT, and so would the batch it starts.
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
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


def test_creases_reach_the_quads_command(cli, meshes, tmp_path):
    """--creases (a run's or a manifest line's) goes to quads alone, as the CLI reads it; it
    changes the key, and a run without it keeps the key of the runs before the option."""
    for bad in (-1, 180, "45"):
        with pytest.raises(ValueError, match="creases"):
            batch.Options(creases=bad)
    (tmp_path / "m.txt").write_text("%s --creases 45\n%s\n" % (EXAMPLE, EXAMPLE))
    on, off = batch.collect([tmp_path / "m.txt"], batch.Options(faces=OPTIONS["faces"]))
    assert (on.options.creases, off.options.creases) == (45, 0)
    assert "creases" not in off.options.meshing() and on.key() != off.key()
    from polycube.batch import task
    cmd = task.command(cli, "quads", EXAMPLE, tmp_path, on.options)
    assert cmd[cmd.index("--creases") + 1] == "45.0"
    assert "--creases" not in task.command(cli, "hex", EXAMPLE, tmp_path, on.options)
    assert "--creases" not in task.command(cli, "quads", EXAMPLE, tmp_path, off.options)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "quads.obj").stat().st_size > 0


def test_cli_batch_without_its_python_says_so(cli, tmp_path):
    p = subprocess.run([cli, "batch", str(EXAMPLE), "--out", str(tmp_path)], capture_output=True,
                       text=True, env=dict(os.environ, POLYCUBE_PYTHON=str(tmp_path / "no-python")))
    assert p.returncode == 1 and "POLYCUBE_PYTHON" in p.stderr and "no-python" in p.stderr


def bounded(p, timeout):
    """(returncode, stderr) of p, started in a session of its own; after timeout seconds its
    whole process group (the batch, its cluster, their steps) is killed and the test fails."""
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        pytest.fail("still running after %d s; stderr:\n%s" % (timeout, err[-3000:]))
    return p.returncode, err


def test_worker_killed_twice_fails_its_mesh_and_the_batch_goes_on(cli, tmp_path):
    """The first mesh's worker is killed on both of its tries: that mesh is `failed`
    (worker_died, at the step it was in) and the others are done. `polycube batch` on a
    LocalCluster of its own with three workers, so that even where neither killed worker comes
    back (a restart that fails under load) one is left to go on with; its process group is
    killed if it has not ended in 10 minutes."""
    names = ["doomed", "m0", "m1", "m2"]
    for i, n in enumerate(names):
        g = generated(seed=50 + i, target_triangles=3000)
        write_off(tmp_path / (n + ".off"), g["V"], g["F"])
    out = tmp_path / "out"
    killed, stop = [], threading.Event()
    killer = threading.Thread(target=kill, args=("%s/.partial/doomed." % out, 2, True, killed, stop))
    killer.start()
    try:
        p = subprocess.Popen([cli, "batch", *[str(tmp_path / (n + ".off")) for n in names],
                              "--out", str(out), "--workers", "3", "--steps", "propose,solve",
                              "--no-report"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ, POLYCUBE_PYTHON=sys.executable),
                             start_new_session=True)
        returncode, err = bounded(p, 600)
    finally:
        stop.set()
        killer.join()
    assert returncode == 2, err
    assert len(killed) == 2, err
    rows = {r["name"]: r for r in pq.read_table(out / "results.parquet").to_pylist()}
    outcomes = {n: (r["status"], r["attempts"], r["error_code"], r["reason"]) for n, r in rows.items()}
    assert "3 done, 1 failed" in err, outcomes
    assert list(rows) == names
    doomed = rows.pop("doomed")
    assert (doomed["status"], doomed["stopped_at"], doomed["error_code"], doomed["attempts"]) == \
        ("failed", "propose", "worker_died", 2)
    assert "worker died on every try" in doomed["reason"]
    assert (out / "doomed" / "log.txt").read_text().count("== propose") == 1   # its last attempt's
    assert all((r["status"], r["attempts"], r["polycube_valid"]) == ("done", 1, True)
               for r in rows.values()), rows
    assert not list((out / ".partial").iterdir())


def test_a_row_lost_with_its_worker_is_computed_again(tmp_path):
    """A mesh finished, but its worker dies before the batch has fetched its row: Dask computes
    the row again and the batch records that one, not an error (a neighbour of a killed mesh
    once failed with `task_error` 'NoneType: None' this way)."""
    with batch.local_cluster(1, dashboard_address=":0") as cluster, Client(cluster) as c:
        f = c.submit(dict, name="m", status="done", pure=False)
        while not f.done():
            time.sleep(0.01)
        [holder] = c.who_has(f)[f.key]
        pid = c.run(os.getpid, workers=[holder])[holder]
        os.kill(pid, signal.SIGKILL)
        deadline = time.monotonic() + 60   # the one worker comes back after a second or more
        while f.status == "finished" and time.monotonic() < deadline:   # until the death is heard of
            time.sleep(0.01)
        assert f.status == "lost"
        job = batch.inputs.Job(name="m", path=str(tmp_path / "m.off"), options=batch.Options())
        assert batch._row(f, job, tmp_path) == {"name": "m", "status": "done"}


# The columns two runs of the same meshes and options share exactly (not their times).
VOLATILE = {"started", "seconds", "run"} | {s + "_s" for s in batch.STEPS}


def element_counts(folder):
    """(faces of quads.obj, hexahedra of hex.mesh or cells of hex.vtk) as the files say."""
    quads = sum(x.startswith("f ") for x in (folder / "quads.obj").read_text().splitlines())
    if (folder / "hex.mesh").exists():
        lines = (folder / "hex.mesh").read_text().split()
        return quads, int(lines[lines.index("Hexahedra") + 1])
    lines = (folder / "hex.vtk").read_text().split()
    return quads, int(lines[lines.index("CELLS") + 1])


def dask_cluster(started, folder, env):
    """`dask scheduler` on a free port of 127.0.0.1 and `dask worker` with two processes of one
    thread, as docs/usage.md starts them, each in a session of its own (appended to started)
    logging into folder; returns the scheduler's address once both workers are there."""
    folder.mkdir()
    dask = str(Path(sys.executable).parent / "dask")

    def start(*args):
        with open(folder / (args[0] + ".log"), "w") as log:   # a file: never a pipe that fills
            started.append(subprocess.Popen([dask, *args], stdout=log, stderr=log, cwd=folder,
                                            env=env, start_new_session=True))

    start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
          "--scheduler-file", str(folder / "scheduler.json"))
    deadline = time.monotonic() + 120
    while not (folder / "scheduler.json").exists():
        assert started[-1].poll() is None and time.monotonic() < deadline, \
            (folder / "scheduler.log").read_text()
        time.sleep(0.1)
    time.sleep(0.5)   # written, then read whole
    address = json.loads((folder / "scheduler.json").read_text())["address"]
    assert address.startswith("tcp://127.0.0.1:")
    start("worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
          "--host", "127.0.0.1", "--local-directory", str(folder / "dask-worker-space"))
    with Client(address, timeout=120) as c:
        c.wait_for_workers(2, timeout=180)
        assert sorted(c.nthreads().values()) == [1, 1]
        # The documented environment variable gives the batch's retry rule.
        assert c.run_on_scheduler(lambda dask_scheduler: dask_scheduler.allowed_failures) == 1
    return address


def stop(started):
    """Ends the processes a test started (their sessions only), workers before the scheduler."""
    while started:
        p = started.pop()
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.mark.slow
def test_real_cluster_gives_the_local_clusters_results(run, meshes, cli, tmp_path):
    """`polycube batch --scheduler` on a cluster of `dask scheduler` and `dask worker` processes
    on 127.0.0.1, with three meshes of the module's batch and its options: the LocalCluster's
    rows and files, byte for byte. Where the scheduler and workers cannot import polycube (no
    PYTHONPATH), the batch says which (exit 1) and runs nothing."""
    bare = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    bare["DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES"] = "1"
    bare["DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION"] = "1.0"   # as docs/usage.md says
    env = dict(bare, PYTHONPATH=str(Path(batch.__file__).parents[2]))   # build/python
    (tmp_path / "three.txt").write_text("".join(   # the module's manifest lines, paths absolute
        "%s %s\n" % (meshes / line.split(" ", 1)[0], line.partition(" ")[2])
        for line in (meshes / "manifest.txt").read_text().splitlines()
        if line.split(" ")[0] in ("example.obj", "ply_part.ply", "stl_part.stl")))

    def batch_on(address, out):
        return bounded(subprocess.Popen(
            [cli, "batch", str(tmp_path / "three.txt"), "--out", str(out), "--scheduler", address,
             "--faces", str(OPTIONS["faces"]), "--cells", str(OPTIONS["cells"]), "--no-report"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            env=dict(os.environ, POLYCUBE_PYTHON=sys.executable), start_new_session=True), 600)

    started, out = [], tmp_path / "out"
    try:
        address = dask_cluster(started, tmp_path / "bare", bare)
        returncode, err = batch_on(address, tmp_path / "bare_out")
        assert returncode == 1, err
        assert "the scheduler, tcp://127.0.0.1:" in err and "cannot import polycube.batch" in err
        assert not list((tmp_path / "bare_out").iterdir())
        stop(started)
        returncode, err = batch_on(dask_cluster(started, tmp_path / "cluster", env), out)
        assert returncode == 0, err
    finally:
        stop(started)
    local = {r["name"]: r for r in run[0].rows}
    names = [r["name"] for r in pq.read_table(out / "results.parquet").to_pylist()]
    assert names == ["example", "ply_part", "stl_part"]
    for r in (results.read_row(out, n) for n in names):
        assert r["status"] == "done" and r["hexes"] > 0, r
        assert {k: v for k, v in r.items() if k not in VOLATILE} == \
            {k: v for k, v in local[r["name"]].items() if k not in VOLATILE}
        assert element_counts(out / r["name"]) == (r["quads"], r["hexes"])
        for f in sorted((run[0].out / r["name"]).iterdir()):
            if f.suffix in (".obj", ".mesh", ".vtk"):
                assert (out / r["name"] / f.name).read_bytes() == f.read_bytes(), f.name
