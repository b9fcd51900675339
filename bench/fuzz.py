"""The random fuzzer of tests/python/test_fuzz.py with a long budget, and the cancel latency.

    .venv/bin/python bench/fuzz.py [--minutes 10] [--seed 100] [--build build] [--latency]

Runs batches of random CLI cases (mutations of examples/example.obj, option values, seam sets) and
random module calls (arrays and keywords, in a child process) until the time is up, seeds
counting up from --seed, and prints every failure: a signal, a hang, an exit code other than 0,
1 or 2 (3 is an internal error), an exception other than PolycubeError / ValueError / TypeError,
an input written over, a temporary left behind. Exits 1 if there was one.

--latency measures instead how long a cancel takes to land: a progress callback returns False at
the first report from inside each long stage (the quads' and hexes' maps, untangling, smoothing;
the proposal's first attempt), and the time from that return to polycube.Cancelled is printed.
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def fuzz(args):
    import test_fuzz as tf
    cli = str(Path(args.build) / "polycube")
    deadline = time.monotonic() + 60 * args.minutes
    failures, cases, seed = [], 0, args.seed
    while time.monotonic() < deadline:
        with tempfile.TemporaryDirectory() as tmp:
            failures += tf.fuzz_cli(cli, Path(tmp), seed, 20)
        cases += 20
        try:
            tf.module_in_child(seed, 20)
        except AssertionError as e:
            failures.append("module seed %d: %s" % (seed, e))
        cases += 20
        print("seed %d: %d cases, %d failure(s) so far" % (seed, cases, len(failures)), flush=True)
        seed += 1
    print("\n".join(failures))
    print("%d cases in %.0f min, %d failure(s)" % (cases, args.minutes, len(failures)))
    return 1 if failures else 0


# The stage running after `done` stages have reported, per call.
RUNNING = {"quads": ["integer", "param", "layout", "refine", "pull_back", "untangle", "quality"],
           "hex": ["integer", "param", "layout", "refine", "pull_back", "untangle (quads)", "grid",
                   "harmonic", "untangle", "smooth", "quality"]}


def latency(args):
    import polycube
    m = polycube.read_mesh(ROOT / "examples" / "example.obj")
    V, F, S = m["V"], m["F"], m["seams"]
    s = polycube.solve(V, F, S)
    calls = [("quads", lambda p: s.quad_mesh(size=args.size / 2, progress=p)),
             ("hex", lambda p: s.hex_mesh(size=args.size, progress=p))]
    for name, call in calls:
        seen = []
        t0 = time.perf_counter()
        call(lambda done, total: seen.append((done, time.perf_counter())) is None)
        print("%s: %.2f s in all" % (name, time.perf_counter() - t0))
        inside = sorted({d for i, (d, _) in enumerate(seen) if i and seen[i - 1][0] == d})
        for stage in inside:
            state = {"last": None}

            def progress(done, total):
                if done == stage and state["last"] == done:
                    state["t"] = time.perf_counter()
                    return False
                state["last"] = done
                return True
            try:
                call(progress)
                print("  %-18s not cancelled" % RUNNING[name][stage])
            except polycube.Cancelled:
                print("  %-18s cancel landed in %.1f ms" % (RUNNING[name][stage], 1e3 * (time.perf_counter() - state["t"])),
                      flush=True)
    state = {}

    def first(done, total):
        state["t"] = time.perf_counter()
        return False
    try:
        polycube.propose(V, F, progress=first)
    except polycube.Cancelled:
        print("propose: cancel at the first poll of the first attempt landed in %.1f ms" %
              (1e3 * (time.perf_counter() - state["t"])))
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--latency", action="store_true")
    parser.add_argument("--size", type=float, default=0.04, help="--latency: the hexes' cell (quads: half)")
    args = parser.parse_args()
    os.environ["POLYCUBE_BUILD_DIR"] = str(Path(args.build).resolve())
    sys.path[:0] = [str(Path(args.build) / "python"), str(ROOT / "tests" / "python")]
    return latency(args) if args.latency else fuzz(args)


if __name__ == "__main__":
    sys.exit(main())
