# The long operators run their native call in a worker thread (jobs.Runner) with progress and
# cancel. Headless there is no event loop for the modal path, so these drive the same Runner
# the modal operator uses, and the blocking execute() path with a real SIGINT.

import os
import signal
import threading
import time

import bpy
import numpy as np
import pytest

from helpers import finished, from_generator, positions, run


def _hex_source(pc):
    src, truth = from_generator(pc, genus=1, seed=41, target_triangles=3000)
    assert run(bpy.ops.polycube.generate)[0] == {'FINISHED'}
    src.polycube.hex.cell_size = 0.04
    return src


def _snapshot(src):
    s = src.polycube
    return (set(bpy.data.objects.keys()), set(bpy.data.meshes.keys()), s.status, s.hex.hexes,
            s.hex.object, positions(src).copy())


def _same(a, b):
    return a[:5] == b[:5] and np.array_equal(a[5], b[5])


def test_runner_cancel_leaves_nothing(fresh, pc):
    from polycube_shape_space import jobs, mesh_io, state
    from polycube_shape_space.jobs import Work
    src = _hex_source(pc)
    s = src.polycube
    data = mesh_io.read_source(src)
    kwargs, msg = state.mesher_inputs(src, data)
    assert kwargs is not None, msg
    after = []

    def steps():
        res = yield Work("hex", lambda progress: state.mesher_call(
            "hex_mesh", data, kwargs, size=0.04, progress=progress))
        after.append(res)      # must not run once cancelled
        return {'FINISHED'}

    before = _snapshot(src)
    runner = jobs.Runner(steps(), pc.Cancelled)
    runner.start()
    while runner.total == 0:           # the first stage reported: the worker is in the core
        assert runner.poll(0.01) is None
    assert 0 < runner.done < runner.total == 11
    runner.cancel()
    t0 = time.perf_counter()
    while not runner.finished:
        assert runner.poll(0.05) is None
    assert runner.cancelled and after == [] and time.perf_counter() - t0 < 30
    assert _same(_snapshot(src), before) and s.hex.object is None


def test_runner_completes_with_the_result(fresh, pc):
    from polycube_shape_space import jobs
    from polycube_shape_space.jobs import Work
    r = pc.random_polycube(genus=0, seed=3, target_triangles=1500)

    def steps():
        res = yield Work("quads", lambda progress: pc.quad_mesh(
            r["V"], r["F"], r["seams"], size=0.1, progress=progress))
        return res["faces"]

    runner = jobs.Runner(steps(), pc.Cancelled)
    faces = runner.run_here()
    assert faces > 0 and (runner.done, runner.total) == (7, 7) and runner.finished


def test_runner_hands_errors_to_the_operator_body(pc):
    from polycube_shape_space import jobs
    from polycube_shape_space.jobs import Work

    def steps():
        try:
            yield Work("bad", lambda progress: pc.quad_mesh(
                np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32), np.zeros((0, 2)),
                progress=progress))
        except pc.PolycubeError as exc:
            return exc.code
        return "no error"

    assert jobs.Runner(steps(), pc.Cancelled).run_here() == "empty_mesh"


def test_sigint_cancels_the_hex_mesh_operator(fresh, pc, monkeypatch):
    # execute() blocks on the worker; Ctrl-C (SIGINT, as in `blender -b`) cancels it. The
    # operator returns CANCELLED and nothing is written. The worker's first progress report
    # sends the signal and waits until the main thread has taken it, so the hex mesh cannot
    # finish first on a busy machine.
    from polycube_shape_space import jobs
    src = _hex_source(pc)
    before = _snapshot(src)
    report = jobs.Runner._progress
    once = threading.Lock()   # one signal, even when the core reports from several threads

    def interrupted(self, done, total):
        if once.acquire(blocking=False):
            os.kill(os.getpid(), signal.SIGINT)
            deadline = time.time() + 20
            while not self.cancelled and time.time() < deadline:
                time.sleep(0.005)
        return report(self, done, total)

    monkeypatch.setattr(jobs.Runner, "_progress", interrupted)
    res, msg = run(bpy.ops.polycube.hex_mesh)
    monkeypatch.setattr(jobs.Runner, "_progress", report)
    assert res == {'CANCELLED'}, msg
    assert _same(_snapshot(src), before)
    assert src.polycube.hex.object is None and "_hex" not in " ".join(bpy.data.objects.keys())
    # And it still works afterwards, uncancelled.
    finished(bpy.ops.polycube.hex_mesh)
    assert src.polycube.hex.hexes > 0


def _handle_source(pc):
    """A genus-1 shape whose tunnel Fill Small Handles fills at Max Area 0.5."""
    src, truth = from_generator(pc, genus=1, seed=4, target_triangles=2000)
    src.polycube.proposal.fill_max_area = 0.5
    return src, truth


def test_fill_small_handles_runs_in_the_worker_and_keeps_the_seams(fresh, pc):
    src, truth = _handle_source(pc)
    me = src.data
    V0 = positions(src).copy()
    seams0 = {tuple(sorted(e.vertices)) for e in me.edges if e.use_seam}
    seen = []
    from polycube_shape_space import jobs
    report = jobs.Runner._progress

    def watched(self, done, total):
        seen.append((done, total))
        return report(self, done, total)

    jobs.Runner._progress = watched
    try:
        res, msg = run(bpy.ops.polycube.fill_small_handles)
    finally:
        jobs.Runner._progress = report
    assert res == {'FINISHED'}, msg
    assert seen == [(0, 1), (1, 1)]                     # the core's progress reached the job
    assert len(me.vertices) - len(me.edges) + len(me.polygons) == 2   # genus 0 now
    # The seams left are the old ones whose edges remain, in the new numbering: each new
    # vertex is an old one at the same place (or a cap's centre).
    P = positions(src)
    old_of = {}
    for v, p in enumerate(P):
        hit = np.flatnonzero(np.abs(V0 - p).max(axis=1) == 0)
        if len(hit):
            old_of[v] = int(hit[0])
    edges = {tuple(sorted(e.vertices)) for e in me.edges}
    kept = {e for e in edges if e[0] in old_of and e[1] in old_of and
            tuple(sorted((old_of[e[0]], old_of[e[1]]))) in seams0}
    assert {tuple(sorted(e.vertices)) for e in me.edges if e.use_seam} == kept
    assert 0 < len(kept) < len(seams0)


def test_fill_small_handles_cancelled_changes_nothing(fresh, pc, monkeypatch):
    from polycube_shape_space import jobs
    src, truth = _handle_source(pc)
    before = _snapshot(src)
    report = jobs.Runner._progress

    def cancelled(self, done, total):
        self.cancel()
        return report(self, done, total)

    monkeypatch.setattr(jobs.Runner, "_progress", cancelled)
    res, msg = run(bpy.ops.polycube.fill_small_handles)
    assert res == {'CANCELLED'}
    assert len(src.data.vertices) == len(truth["V"]) and _same(_snapshot(src), before)
    with pytest.raises(pc.Cancelled):
        pc.fill_small_handles(truth["V"], truth["F"], 0.5, progress=lambda done, total: False)


@pytest.mark.parametrize("name", ["hex_mesh", "quad_mesh", "propose_seams", "parameterize",
                                  "fill_small_handles"])
def test_long_operators_are_modal_jobs(name):
    import polycube_shape_space.mesher_operators as ops
    cls = getattr(ops, "POLYCUBE_OT_" + name)
    assert {'REGISTER', 'UNDO'} <= cls.bl_options
    assert hasattr(cls, "invoke") and hasattr(cls, "modal")
