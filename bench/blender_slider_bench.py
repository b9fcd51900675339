#!/usr/bin/env python3
"""Headless benchmark of the add-on's live slider update (evaluate + check + foreach_set,
no re-solve) on PillarGrid polycubes, up to ~1,000 patches. Target: < 16 ms per update.

    .venv/bin/python bench/blender_slider_bench.py [--pillars 4 8 14] [--json out.json]
"""

import argparse
import json
import sys
import time

import blender_env


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pillars", type=int, nargs="+", default=[4, 8, 14])
    ap.add_argument("--updates", type=int, default=50)
    ap.add_argument("--json", default="")
    args = blender_env.parse_args(ap)
    import bpy
    import numpy as np
    import polycube
    rows = []
    for p in args.pillars:
        blender_env.fresh_addon_scene(bpy)
        from polycube_shape_space import state
        r = polycube.random_polycube(seed=1, pillars=p, target_triangles=max(4000, 60 * p * p))
        obj = blender_env.generator_object(bpy, "grid", r)
        t = time.perf_counter()
        assert bpy.ops.polycube.generate() == {'FINISHED'}
        gen_ms = (time.perf_counter() - t) * 1e3
        st = obj.polycube
        times = []
        for k in range(args.updates):
            t = time.perf_counter()
            st.coefficients[k % len(st.coefficients)].value = 0.0005 * ((k % 7) - 3)
            times.append((time.perf_counter() - t) * 1e3)
        # The parts: core evaluate + check alone.
        sol = state.get_solution(obj)[0]["solution"]
        c = np.zeros(st.dimension)
        t = time.perf_counter()
        for _ in range(args.updates):
            sol.evaluate(c)
            sol.check(c)
        core_ms = (time.perf_counter() - t) * 1e3 / args.updates
        row = {"pillars": p, "patches": st.patches, "nodes": st.nodes,
               "triangles": len(r["F"]), "generate_ms": round(gen_ms, 1),
               "update_ms_median": round(float(np.median(times)), 3),
               "update_ms_max": round(float(np.max(times)), 3),
               "core_evaluate_check_ms": round(core_ms, 3)}
        rows.append(row)
        print(json.dumps(row), flush=True)
    blender_env.write_json(args.json, rows)
    worst = max(r["update_ms_median"] for r in rows)
    print("slider update median (largest grid): %.2f ms (target < 16 ms)" % worst)
    return 0 if worst < 16 else 1


if __name__ == "__main__":
    sys.exit(main())
