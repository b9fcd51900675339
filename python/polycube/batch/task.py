"""One mesh of a batch, run in a Dask worker: the CLI's steps, each in a subprocess with the
mesh's time and memory limits, so a task gives exactly what the single-mesh commands give.

Everything is written in DIR/.partial/<name>.<id>/ and renamed to DIR/<name>/ when the mesh is
finished (done, failed or timed out), its row last in result.json: a folder DIR/<name>/ is
always whole. A partial folder left behind is a lost attempt (a killed worker, a crash); the
next attempt counts them and removes them."""

import datetime
import json
import os
import shutil
import signal
import socket
import subprocess
import time
import uuid
from pathlib import Path

OUTPUT = {"propose": "seams.obj", "solve": "polycube.obj", "param": "polycube_mesh.obj",
          "quads": "quads.obj", "hex": "hex.%s"}
PARTIAL = ".partial"


class Crashed(RuntimeError):
    """A step died of a signal: raised so that Dask retries the mesh (retries=1); carries the
    attempt's row and folder for the failure recorded after the last try."""

    def __init__(self, row, partial):
        super().__init__(row["reason"])
        self.row, self.partial = row, partial

    def __reduce__(self):
        return Crashed, (self.row, self.partial)


def now():
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


def row_for(job, attempts):
    """The row of a mesh before it runs: every figure unknown."""
    o = job.options
    return {"name": job.name, "input": job.path, "status": "running", "stopped_at": "",
            "reason": "", "error_code": "", "attempts": attempts, "worker": socket.gethostname(),
            "started": now(), "seconds": 0.0, **{s + "_s": None for s in OUTPUT},
            "steps": ",".join(o.steps), "faces": o.faces, "size": o.size, "cells": o.cells,
            "timeout": o.timeout, "memory_limit": o.memory_limit, "hex_format": o.hex_format,
            "creases": o.creases, "key": job.key(), "limits": o.limits()}


def read_input(job, work):
    """The mesh as the CLI reads it: OBJ (with seams) and OFF as they are, PLY and STL through
    meshio into work/input.obj. Returns (path, triangles, vertices)."""
    if Path(job.path).suffix.lower() in (".obj", ".off"):
        import polycube
        m = polycube.read_mesh(job.path)
        return job.path, len(m["F"]), len(m["V"])
    import meshio
    import numpy as np
    m = meshio.read(job.path)
    tris = []
    for block in m.cells:
        c = np.asarray(block.data)
        if c.ndim == 2 and c.shape[1] >= 3:   # polygons fanned as the OBJ reader fans them
            tris += [c[:, [0, k, k + 1]] for k in range(1, c.shape[1] - 1)]
    if not tris:
        raise ValueError("%s: no faces" % job.path)
    F = np.concatenate(tris)
    path = str(work / "input.obj")
    with open(path, "w") as f:
        f.writelines("v %.17g %.17g %.17g\n" % tuple(v) for v in np.asarray(m.points)[:, :3])
        f.writelines("f %d %d %d\n" % tuple(t) for t in F + 1)
    return path, len(F), len(m.points)


def command(cli, step, mesh, work, o):
    out = OUTPUT[step] % o.hex_format if step == "hex" else OUTPUT[step]
    cmd = [cli, step, mesh, "-o", str(work / out), "--json", str(work / (step + ".json"))]
    if step == "quads" and (o.faces or o.size):
        cmd += ["--faces", str(o.faces)] if o.faces else ["--size", repr(o.size)]
    if step == "quads" and o.creases:
        cmd += ["--creases", repr(float(o.creases))]
    if step == "hex" and (o.cells or o.size):
        cmd += ["--cells", str(o.cells)] if o.cells else ["--size", repr(o.size)]
    return cmd


def limited(cmd, timeout, memory_gb, log):
    """Runs cmd in its own process group, dying with this process (setpriv --pdeathsig), within
    memory_gb of address space (prlimit --as) and killed after timeout seconds. Returns
    (returncode, timed_out)."""
    prefix = []
    if shutil.which("setpriv"):
        prefix += ["setpriv", "--pdeathsig", "KILL", "--"]
    if memory_gb:
        if not shutil.which("prlimit"):
            raise RuntimeError("--memory-limit needs prlimit (util-linux) on the workers")
        prefix += ["prlimit", "--as=%d" % int(memory_gb * 2**30), "--"]
    log.write("$ %s\n" % " ".join(cmd))
    log.flush()
    p = subprocess.Popen(prefix + cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=log, start_new_session=True)
    try:
        return p.wait(timeout=timeout), False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        return p.returncode, True


def figures(step, j):
    """The row's counts and quality figures from a step's JSON."""
    out = {k: j.get(k) for k in ("nodes", "arcs", "patches", "genus", "dimension", "reoriented")
           if k in j}
    if "valid" in j:
        out["layout_valid" if step == "propose" else "polycube_valid"] = j["valid"]
    if step == "propose":
        out.update(charts=j.get("charts"), maps=j.get("maps"), propose_attempts=j.get("attempts"))
    p = j.get("parameterization", {})
    if p:
        out.update(param_inverted=p["inverted"], dirichlet_mean=p["dirichlet_mean"])
    q = j.get("quads", {})
    if q:
        out.update(quads=q["faces"], quads_irregular=q["irregular"],
                   quads_min_sj=q["min_scaled_jacobian"], quads_mean_sj=q["mean_scaled_jacobian"],
                   quads_inverted=q["inverted"], quads_folded=q["folded"],
                   quads_crushed=q["crushed"], quads_hausdorff=q["hausdorff"])
    h = j.get("hex", {})
    if h:
        out.update(hexes=h["hexes"], hex_min_sj=h["min_scaled_jacobian"],
                   hex_mean_sj=h["mean_scaled_jacobian"], hex_inverted=h["inverted"],
                   hex_crushed=h["crushed"], hex_boundary_folded=h["boundary_folded"],
                   hex_hausdorff=h["hausdorff"], hex_histogram=h["histogram"])
    return out


def why(returncode, j, log_path):
    """(error code, reason) of a failed step: its JSON's first error, else stderr's last line."""
    errors = (j or {}).get("errors") or []
    if errors:
        more = " (and %d more)" % (len(errors) - 1) if len(errors) > 1 else ""
        return errors[0]["code"], "%s: %s%s" % (errors[0]["code"], errors[0]["message"], more)
    lines = [x for x in Path(log_path).read_text(errors="replace").splitlines()
             if x.strip() and not x.startswith(("$ ", "== "))]
    return "", "exit %d: %s" % (returncode, lines[-1] if lines else "no message")


def partials(out, name):
    return sorted((Path(out) / PARTIAL).glob(name + ".*"))


def commit(row, work, out):
    """Writes the row into work/result.json and renames work to out/<name>, replacing an older
    result; removes the attempts the mesh lost before."""
    work, final = Path(work), Path(out) / row["name"]
    tmp = work / "result.json.tmp"
    tmp.write_text(json.dumps(row, indent=1) + "\n")
    os.replace(tmp, work / "result.json")
    old = None
    if final.exists():
        old = final.parent / PARTIAL / ("%s.%s.old" % (row["name"], uuid.uuid4().hex))
        os.replace(final, old)
    os.replace(work, final)
    for p in partials(out, row["name"]):
        shutil.rmtree(p, ignore_errors=True)
    return row


def finish(row, status, t0, stopped_at="", reason="", error_code=""):
    row.update(status=status, stopped_at=stopped_at, reason=reason, error_code=error_code,
               seconds=time.monotonic() - t0)
    return row


def run_mesh(job, out, cli, run_id):
    """Runs the mesh's steps; returns its row once DIR/<name>/ is in place. Raises Crashed when
    a step died of a signal (Dask's retry runs the mesh again). A mesh this run (run_id) has
    finished already is not run again: its row is returned."""
    try:
        with open(Path(out) / job.name / "result.json") as f:
            done = json.load(f)
        if done.get("run") == run_id:
            return done
    except (OSError, ValueError):
        pass
    t0 = time.monotonic()
    o = job.options
    attempts = 1 + len(partials(out, job.name))
    work = Path(out) / PARTIAL / ("%s.%s" % (job.name, uuid.uuid4().hex))
    work.mkdir(parents=True)
    row = dict(row_for(job, attempts), run=run_id)
    log_path = work / "log.txt"
    with open(log_path, "a") as log:
        try:
            mesh, row["triangles"], row["vertices"] = read_input(job, work)
        except Exception as exc:   # unreadable, missing, malformed: this mesh fails, not the batch
            code = getattr(exc, "code", "")
            return commit(finish(row, "failed", t0, "read", "%s" % exc, code), work, out)
        for step in o.steps:
            log.write("== %s\n" % step)
            left = None if o.timeout is None else o.timeout - (time.monotonic() - t0)
            if left is not None and left <= 0:
                return commit(finish(row, "timed_out", t0, step, "timed out after %g s" % o.timeout), work, out)
            t = time.monotonic()
            rc, timed_out = limited(command(cli, step, mesh, work, o), left, o.memory_limit, log)
            row[step + "_s"] = time.monotonic() - t
            j = None
            if (work / (step + ".json")).exists():
                with open(work / (step + ".json")) as f:
                    j = json.load(f)
                row.update(figures(step, j))
            if timed_out:
                return commit(finish(row, "timed_out", t0, step, "timed out after %g s" % o.timeout), work, out)
            if rc != 0 and o.memory_limit:
                log.flush()
                text = log_path.read_text(errors="replace")
                # The CLI reports an allocation that failed ("out of memory", exit 1); an
                # abort on std::bad_alloc elsewhere says so too.
                if "out of memory" in text or "bad_alloc" in text:
                    reason = "memory limit of %g GB reached" % o.memory_limit
                    return commit(finish(row, "failed", t0, step, reason, "memory_limit"), work, out)
            if rc < 0:
                reason = "crashed: %s" % signal.Signals(-rc).name
                raise Crashed(finish(row, "failed", t0, step, reason, "crashed"), str(work))
            if rc != 0:
                code, reason = why(rc, j, log_path)
                return commit(finish(row, "failed", t0, step, reason, code), work, out)
            if step == "propose":
                mesh = str(work / OUTPUT["propose"])
    return commit(finish(row, "done", t0), work, out)


def record_lost(job, out, reason, error_code):
    """The row of a mesh whose last attempt left no row (its worker died): failed, at the step
    its newest lost attempt was in, that attempt's folder kept as the mesh's."""
    lost = sorted(partials(out, job.name), key=lambda p: p.stat().st_mtime)
    row = row_for(job, max(1, len(lost)))
    work = lost[-1] if lost else None
    step = ""
    if work and (work / "log.txt").exists():
        started = [x[3:] for x in (work / "log.txt").read_text().splitlines() if x.startswith("== ")]
        step = started[-1] if started else "read"
    if work is None:
        work = Path(out) / PARTIAL / ("%s.%s" % (job.name, uuid.uuid4().hex))
        work.mkdir(parents=True)
    row.update(status="failed", stopped_at=step, reason=reason, error_code=error_code)
    return commit(row, work, out)


def commit_crashed(exc, out):
    """The failure of a mesh whose steps crashed on every try."""
    return commit(exc.row, exc.partial, out)
