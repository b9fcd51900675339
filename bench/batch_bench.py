"""polycube batch on 40 meshes (the 20 closed libcgal-demo meshes of the proposal's table, each
twice) on a LocalCluster of 1 and of 2 workers: meshes per minute and the speed-up, the table of
docs/benchmarks.md (Batch meshing).

    .venv/bin/python bench/batch_bench.py [--build-dir build] [--workers 1 2] [--steps STEPS...]
                                          [--meshes N] [--out DIR]

A row per step list and worker count: every mesh goes through the steps (default
propose,solve,param,quads; `--steps propose,solve,param,quads propose,solve,param,quads,hex`
adds the hex rows, hexes at --cells, default 300); --meshes takes the first N of the 40 (a
quick check). The cluster is started before the clock, so the figures are the batch's, not
Dask's start-up; the speed-up is against the same steps' first worker count. load is the
machine's 1-minute load average over the run (on a shared machine the speed-up means little
when it is far above the worker count).
"""

import argparse
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MESHES = ["fandisk", "eight", "knot1", "couplingdown", "handle", "rotor", "spool", "pinion",
          "cow", "homer", "bunny00", "triceratops", "elephant", "femur", "anchor_dense", "elk",
          "rotor_small", "bull", "camel", "man"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default=os.environ.get("POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build")))
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", nargs="+", default=["propose,solve,param,quads"])
    ap.add_argument("--meshes", type=int, default=2 * len(MESHES))
    ap.add_argument("--cells", type=int, default=300)
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--out", default=None, help="keep the batches here (default a temporary folder)")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.build_dir, "python"))
    from dask.distributed import Client
    from polycube import batch

    cgal = os.path.join(args.build_dir, "cgal", "data", "meshes")
    paths = [os.path.join(cgal, m + ".off") for m in MESHES]
    missing = [p for p in paths if not os.path.exists(p)]
    if missing:
        raise SystemExit("no libcgal-demo meshes (.ci/setup installs them): %s" % missing[0])
    out = args.out or tempfile.mkdtemp(prefix="polycube_batch_bench_")
    manifest = os.path.join(out, "cgal_twice.txt")
    os.makedirs(out, exist_ok=True)
    with open(manifest, "w") as f:
        f.writelines(p + "\n" for p in (paths + paths)[:args.meshes])
    rows = []
    for steps in args.steps:
        last = steps.split(",")[-1]
        first_wall = None
        for n in args.workers:
            with batch.local_cluster(n, dashboard_address=None) as cluster, Client(cluster) as client:
                load0, t0 = os.getloadavg()[0], time.monotonic()
                b = batch.run([manifest], os.path.join(out, "%s_workers%d" % (last, n)),
                              client=client, steps=steps, cells=args.cells, timeout=args.timeout,
                              report=False, cli=os.path.join(args.build_dir, "polycube"))
                wall = time.monotonic() - t0
                load = (load0 + os.getloadavg()[0]) / 2   # the machine's, this run's included
            first_wall = first_wall or wall
            status = list(b.status().values())
            rows.append((last, n, len(status), status.count("done"), status.count("failed"),
                         status.count("timed_out"), wall, first_wall / wall,
                         sum(r["seconds"] for r in b.rows), sum(r.get("quads") or 0 for r in b.rows),
                         sum(r.get("hexes") or 0 for r in b.rows), load))
            print("to %s, workers %d: %.0f s" % (last, n, wall), file=sys.stderr)
    print("| steps to | workers | meshes | done | failed | timed out | wall s | meshes / min | "
          "speed-up | sum of mesh s | quads | hexes | load |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for last, n, meshes, done, failed, timed_out, wall, speedup, busy, quads, hexes, load in rows:
        print("| %s | %d | %d | %d | %d | %d | %.0f | %.1f | %.2f× | %.0f | %s | %s | %.1f |" % (
            last, n, meshes, done, failed, timed_out, wall, 60 * meshes / wall, speedup, busy,
            "{:,}".format(quads), "{:,}".format(hexes), load))
    print("outputs:", out, file=sys.stderr)


if __name__ == "__main__":
    main()
