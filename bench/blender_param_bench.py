#!/usr/bin/env python3
"""Headless benchmark of Parameterize in the add-on: the core call against the whole operator
(reading the mesh, building the copy, shape keys, UV map) on random polycubes.

    .venv/bin/python bench/blender_param_bench.py [--triangles 10000 100000] [--json out.json]
"""

import argparse
import json
import sys
import time

import blender_env


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--triangles", type=int, nargs="+", default=[10000, 100000])
    ap.add_argument("--genus", type=int, default=1)
    ap.add_argument("--json", default="")
    args = blender_env.parse_args(ap)
    import bpy
    import polycube
    rows = []
    for t in args.triangles:
        blender_env.fresh_addon_scene(bpy)
        from polycube_shape_space import state
        r = polycube.random_polycube(seed=1, genus=args.genus, target_triangles=t, smooth=0.3)
        obj = blender_env.generator_object(bpy, "shape", r)
        assert bpy.ops.polycube.generate() == {'FINISHED'}
        t0 = time.perf_counter()
        assert bpy.ops.polycube.parameterize() == {'FINISHED'}
        op_ms = (time.perf_counter() - t0) * 1e3
        sol = state.get_solution(obj)[0]["solution"]
        t0 = time.perf_counter()
        res = sol.parameterize()
        core_ms = (time.perf_counter() - t0) * 1e3
        s = obj.polycube
        row = {"triangles": len(r["F"]), "patches": s.patches,
               "split_vertices": s.mesh.split_vertices, "operator_ms": round(op_ms, 1),
               "core_ms": round(core_ms, 1), "addon_ms": round(op_ms - core_ms, 1),
               "dirichlet_mean": round(s.mesh.dirichlet_mean, 4),
               "inverted": s.mesh.inverted, "degenerate": s.mesh.degenerate}
        rows.append(row)
        print(json.dumps(row), flush=True)
    blender_env.write_json(args.json, rows)
    return 0 if all(r["inverted"] == 0 and r["degenerate"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
