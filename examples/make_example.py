#!/usr/bin/env python3
"""Regenerate examples/example.obj: a smoothed genus-1 polycube-like shape with a face with a
hole, its layout graph as `l` seam elements (seeded, deterministic).

    .venv/bin/python examples/make_example.py [--build-dir build/python]
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build-dir", default=os.environ.get(
        "POLYCUBE_BUILD_DIR", os.path.join(ROOT, "build", "python")))
    ap.add_argument("--out", default=os.path.join(HERE, "example.obj"))
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    if os.path.isdir(os.path.join(args.build_dir, "python")):   # the CMake build dir
        args.build_dir = os.path.join(args.build_dir, "python")
    sys.path.insert(0, args.build_dir)
    import polycube
    r = polycube.random_polycube(seed=args.seed, genus=1, boxes=2, face_with_hole=True,
                                 target_triangles=6000, smooth=0.5, bend=0.25, noise=0.0,
                                 random_pose=False)
    with open(args.out, "w") as f:
        f.write("# Polycube Shape Space example: genus %d, %d nodes, %d arcs, %d patches, "
                "%d inner loops\n" % (r["genus"], r["nodes"], r["arcs"], r["patches"],
                                      r["inner_loops"]))
        f.write("# made by examples/make_example.py --seed %d; l = layout graph edges (seams)\n"
                % args.seed)
        f.write("o example\n")
        for v in r["V"]:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for t in r["F"]:
            f.write("f %d %d %d\n" % tuple(int(i) + 1 for i in t))
        for a, b in r["seams"]:
            f.write("l %d %d\n" % (int(a) + 1, int(b) + 1))
    print("%s: %d vertices, %d triangles, %d seam edges; genus %d, %d patches, %d inner loops"
          % (args.out, len(r["V"]), len(r["F"]), len(r["seams"]), r["genus"], r["patches"],
             r["inner_loops"]))


if __name__ == "__main__":
    main()
