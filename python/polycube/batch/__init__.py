"""Batch meshing of whole datasets on Dask distributed: `polycube batch` / `polycube.batch.run`.

Every mesh is one Dask task in a worker process (one per core on a LocalCluster by default, or
the workers of the cluster at --scheduler); the task runs the CLI's steps in subprocesses with
the mesh's timeout and memory limit (polycube.batch.task). A killed worker loses that attempt
only: Dask runs it again once (allowed-failures 1), a crashed step likewise (retries=1), then
the mesh is recorded as failed and the batch goes on. Outputs: DIR/<name>/ per mesh,
DIR/results.parquet and results.csv (polycube.batch.results), DIR/report.html
(polycube.batch.report). Dask, pyarrow and meshio are imported only here, when a batch runs."""

import argparse
import dataclasses
import logging
import os
import shutil
import sys
import time
import uuid
import warnings
from pathlib import Path

from . import results, task
from .inputs import STEPS, Job, Options, add_mesh_options, collect  # noqa: F401

DEPENDENCIES = ("dask", "distributed", "pyarrow")


@dataclasses.dataclass
class Batch:
    """What run() returns: one row per mesh in input order (as in results.parquet), the names
    a resumed run found finished and left alone, and the dashboard's address."""
    rows: list
    skipped: list
    dashboard: str
    out: Path

    def status(self):
        return {r["name"]: r["status"] for r in self.rows}


def local_cluster(workers=None, **kw):
    """A LocalCluster of `workers` processes (default one per core) of one thread each, whose
    scheduler gives a task that lost its worker one more try (allowed-failures 1) and sends a
    worker no task it cannot start at once (worker-saturation 1.0; Dask's 1.1 gives a one-thread
    worker two, and its death would count against both)."""
    import dask
    from dask.distributed import LocalCluster
    config = {"distributed.scheduler.allowed-failures": 1,
              "distributed.scheduler.worker-saturation": 1.0}
    with dask.config.set(config), warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Port .* is already in use", UserWarning)   # it takes another
        return LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                            processes=True, silence_logs=logging.ERROR, **kw)


def find_cli(cli=None):
    """The polycube CLI the tasks run: cli, $POLYCUBE_CLI, the build tree's (build/polycube
    beside build/python/polycube) or `polycube` on PATH."""
    here = Path(__file__).absolute().parents[3] / "polycube"
    for c in (cli, os.environ.get("POLYCUBE_CLI"), str(here), shutil.which("polycube")):
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise FileNotFoundError("no polycube CLI: pass cli= (--cli) or set POLYCUBE_CLI")


class _Progress:
    """Meshes done / failed / running with an ETA: a rich bar on a terminal, else a line per
    finished mesh."""

    def __init__(self, total, show):
        self.total, self.bar = total, None
        if show and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeRemainingColumn)
            self.bar = Progress(TextColumn("polycube batch"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.fields[counts]}"), TimeRemainingColumn(),
                                console=Console(stderr=True))
            self.bar.start()
            self.task = self.bar.add_task("", total=total, counts="")
        self.show = show

    def update(self, rows, running, row=None):
        done = sum(r["status"] == "done" for r in rows)
        counts = "done %d  failed %d  running %d" % (done, len(rows) - done, running)
        if self.bar:
            self.bar.update(self.task, completed=len(rows), counts=counts)
        elif self.show and row is not None:
            print("[%d/%d] %s %s%s" % (len(rows), self.total, row["name"], row["status"],
                                       " at %s: %s" % (row["stopped_at"], row["reason"])
                                       if row["status"] != "done" else ""), file=sys.stderr)

    def close(self):
        if self.bar:
            self.bar.stop()


def _row(future, job, out):
    """The row of a finished future, recording the failures its task could not. A result whose
    worker died before it was fetched is computed again (the future is 'lost' meanwhile):
    exception() waits for that."""
    from distributed import KilledWorker
    exc = future.exception()
    if exc is None and future.status == "finished":
        return future.result()
    if isinstance(exc, task.Crashed):
        return task.commit_crashed(exc, out)
    if isinstance(exc, KilledWorker):
        return task.record_lost(job, out, "its worker died on every try (killed, or out of memory)",
                                "worker_died")
    reason = "%s: %s" % (type(exc).__name__, exc) if exc else "its task ended %s" % future.status
    return task.record_lost(job, out, reason, "task_error")


def _check_imports(client):
    """Raises ValueError naming the scheduler or workers that cannot import polycube.batch: the
    scheduler too unpickles every task (distributed 2026.11 does), so each mesh would fail alike."""
    def importable():   # local, so pickled by value: it must reach them without polycube
        try:
            import polycube.batch.task  # noqa: F401
            return True
        except ImportError:
            return False
    where = [] if client.run_on_scheduler(importable) else ["the scheduler"]
    # A worker gone meanwhile gives no answer (ignored): its meshes go to the others.
    where += sorted(w for w, ok in client.run(importable, on_error="ignore").items() if not ok)
    if where:
        raise ValueError("%s cannot import polycube.batch: start %s with build/python on "
                         "PYTHONPATH or the polycube wheel installed (docs/usage.md, Batch)"
                         % (", ".join(where), "it" if len(where) == 1 else "them"))


NO_WORKERS_S = 120   # the meshes left fail when the cluster has had no worker this long


def _submit_and_wait(client, jobs, out, cli, progress, rows):
    """Submits the jobs as the cluster's threads come free, so that a worker never holds a mesh
    it is not running (a worker's death counts against every task it holds), and records each
    mesh as it finishes, releasing its result at once (a result kept on a worker that dies
    would be computed again)."""
    run_id = uuid.uuid4().hex[:8]
    queue, pending, asked, threads, seen = list(jobs), {}, 0.0, 1, time.monotonic()
    while queue or pending:
        if time.monotonic() - asked > 1:
            asked = time.monotonic()
            threads = sum(client.nthreads().values())
            seen = asked if threads else seen
            if asked - seen > NO_WORKERS_S:   # a cluster that lost every worker for good
                for j in list(pending.values()) + queue:
                    rows[j.name] = task.record_lost(j, out, "no worker left in the cluster for %d s"
                                                    % NO_WORKERS_S, "no_workers")
                return
            threads = max(1, threads)
        while queue and len(pending) < threads:
            j = queue.pop(0)
            f = client.submit(task.run_mesh, j, str(out), cli, run_id, retries=1, pure=False,
                              key="polycube-%s-%s" % (j.name, run_id))
            pending[f] = j
        done = [f for f in pending if f.done()]
        for f in done:
            row = _row(f, pending.pop(f), out)
            f.release()
            rows[row["name"]] = row
            progress.update(list(rows.values()), len(pending), row)
        progress.update(list(rows.values()), len(pending))
        if not done:
            time.sleep(0.1)


def run(inputs, out, *, steps=STEPS, faces=None, size=None, cells=None, timeout=None,
        memory_limit=None, hex_format="mesh", creases=0, scheduler=None, workers=None, resume=False,
        client=None, report=True, thumbnails=True, progress=False, cli=None, python=None):
    """Meshes every mesh of inputs (mesh files, folders, manifests) into out; see the module's
    docstring and docs/usage.md. The cluster: client (a dask Client), else the scheduler at
    `scheduler` (tcp://host:8786), else a LocalCluster of `workers` processes. resume leaves
    the meshes already finished with the same options. python renders the thumbnails
    (default this one). Returns a Batch."""
    options = Options(steps=steps, faces=faces, size=size, cells=cells, timeout=timeout,
                      memory_limit=memory_limit, hex_format=hex_format, creases=creases)
    out = Path(out).absolute()
    jobs = collect(inputs if isinstance(inputs, (list, tuple)) else [inputs], options, out)
    cli = find_cli(cli)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    skipped = [j.name for j in jobs if resume and results.finished(j, results.read_row(out, j.name))]
    todo = [j for j in jobs if j.name not in skipped]
    from dask.distributed import Client
    cluster = None
    if client is None:
        if scheduler:
            client = own = Client(scheduler)
        else:
            cluster = local_cluster(workers, dashboard_address=":8787")
            client = own = Client(cluster)
    else:
        own = None
    bar = None
    try:
        dashboard = client.dashboard_link
        _check_imports(client)
        if progress:
            print("polycube batch: %d meshes (%d finished before), %d workers; dashboard %s"
                  % (len(jobs), len(skipped), len(client.scheduler_info()["workers"]), dashboard),
                  file=sys.stderr)
        bar = _Progress(len(todo), progress)
        _submit_and_wait(client, todo, out, cli, bar, rows)
    finally:
        if bar:
            bar.close()
        if own is not None:
            own.close()
        if cluster is not None:
            cluster.close()
        recorded = [r for r in (results.read_row(out, j.name) for j in jobs) if r is not None]
        if recorded:
            results.write_tables(out, recorded)
    table = [results.read_row(out, j.name) for j in jobs]
    if report:
        from . import report as report_module
        report_module.write(out, table, render=thumbnails, python=python)
    return Batch(table, skipped, dashboard, out)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="polycube batch", description="Mesh every mesh of INPUTS on Dask: a LocalCluster "
        "with one worker process per core, or the cluster at --scheduler. Writes DIR/<name>/, "
        "DIR/results.parquet, results.csv and report.html. Exit 0 when every mesh is done, 2 "
        "when one failed or timed out, 1 on an error of the batch itself, 130 on Ctrl-C.")
    ap.add_argument("inputs", nargs="+", metavar="INPUTS",
                    help="meshes (.obj .off .ply .stl), folders of them, manifests (a path a line, "
                    "then that mesh's options)")
    ap.add_argument("--out", required=True, metavar="DIR")
    add_mesh_options(ap)
    ap.add_argument("--scheduler", metavar="ADDRESS", help="a running cluster, tcp://host:8786")
    ap.add_argument("--workers", type=int, help="LocalCluster workers (default one per core)")
    ap.add_argument("--resume", action="store_true", help="leave the meshes finished before")
    ap.add_argument("--no-report", action="store_true", help="no report.html")
    ap.add_argument("--no-thumbnails", action="store_true", help="report.html without pictures")
    ap.add_argument("--cli", help="the polycube CLI the tasks run (default $POLYCUBE_CLI)")
    args = ap.parse_args(argv)
    missing = [m for m in DEPENDENCIES if not _importable(m)]
    if missing:
        print("polycube batch: %s needs %s: pip install 'dask[distributed]' 'pyarrow<24' "
              "(.ci/requirements.txt)" % (sys.executable, ", ".join(missing)), file=sys.stderr)
        return 1
    kw = {k: v for k, v in vars(args).items() if v is not None and k in
          ("steps", "faces", "size", "cells", "timeout", "memory_limit", "hex_format", "creases")}
    try:
        batch = run(args.inputs, args.out, scheduler=args.scheduler, workers=args.workers,
                    resume=args.resume, report=not args.no_report,
                    thumbnails=not args.no_thumbnails, progress=True, cli=args.cli, **kw)
    except KeyboardInterrupt:
        print("polycube batch: interrupted; --resume goes on from here", file=sys.stderr)
        return 130
    except (ValueError, OSError) as exc:
        print("polycube batch: %s" % exc, file=sys.stderr)
        return 1
    status = batch.status().values()
    print("polycube batch: %d done, %d failed, %d timed out; %s" % (
        sum(s == "done" for s in status), sum(s == "failed" for s in status),
        sum(s == "timed_out" for s in status), batch.out / "report.html"), file=sys.stderr)
    return 0 if all(s == "done" for s in status) else 2


def _importable(name):
    import importlib.util
    return importlib.util.find_spec(name) is not None
