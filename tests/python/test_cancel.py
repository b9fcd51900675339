# A progress callback returning False cancels the long calls: the core stops at its next step
# and the binding raises polycube.Cancelled (nothing is returned). Ctrl-C stops the CLI.

import signal
import subprocess
import time

import pytest

import polycube
from conftest import generated, write_obj


def test_cancelled_is_a_runtime_error():
    assert issubclass(polycube.Cancelled, RuntimeError)
    assert not issubclass(polycube.Cancelled, ValueError)   # not an input error


@pytest.mark.parametrize("stop_at", [1, 3, 8])
def test_hex_mesh_cancels_at_a_stage(stop_at):
    r = generated(seed=5, genus=1)
    calls = []

    def progress(done, total):
        calls.append((done, total))
        return done < stop_at

    with pytest.raises(polycube.Cancelled):
        polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.08, progress=progress)
    # Each stage once (the long loops report their stage again while they run), no call after
    # the cancel.
    assert stages(calls) == [(k, 11) for k in range(1, stop_at + 1)] and calls[-1] == (stop_at, 11)


def test_hex_and_quad_progress_count_their_stages():
    r = generated(seed=5, genus=1)
    hexes, quads = [], []
    h = polycube.hex_mesh(r["V"], r["F"], r["seams"], size=0.08,
                          progress=lambda d, t: hexes.append((d, t)))
    q = polycube.quad_mesh(r["V"], r["F"], r["seams"], size=0.08,
                           progress=lambda d, t: quads.append((d, t)))
    assert h["hexes"] > 0 and stages(hexes) == [(k, 11) for k in range(1, 12)]
    assert q["faces"] > 0 and stages(quads) == [(k, 7) for k in range(1, 8)]


def stages(calls):
    """The reports without their repeats: a long loop reports where its stage stands again."""
    return [c for i, c in enumerate(calls) if i == 0 or c != calls[i - 1]]


def inner_reports(call):
    """The stages whose loops reported while they ran (a report repeated), in a full run."""
    calls = []
    call(lambda done, total: calls.append((done, total)) is None)
    return sorted({c[0] for i, c in enumerate(calls) if i and c == calls[i - 1]})


@pytest.mark.parametrize("mesher", ["quad_mesh", "hex_mesh"])
def test_a_cancel_lands_inside_each_long_stage(mesher):
    # The long loops (the map's relaxation and untangling, the quads' untangling, the hexes'
    # harmonic map, untangling and smoothing) report their stage at their first step, then every 0.1 s: a
    # callback cancelling at the first such report stops the call there, within the stage.
    r = generated(seed=5, genus=1)
    s = polycube.solve(r["V"], r["F"], r["seams"])
    call = lambda progress: getattr(s, mesher)(size=0.08, progress=progress)  # noqa: E731
    inside = inner_reports(call)
    assert 1 in inside   # the map onto the integer polycube: its relaxation always runs
    if mesher == "hex_mesh":
        assert 8 in inside   # the harmonic map of the interior, between its coordinates
        assert 9 in inside   # smoothing
    for stage in inside:
        calls = []

        def progress(done, total):
            calls.append((done, total))
            return not (done == stage and len(calls) > 1 and calls[-2] == calls[-1])
        with pytest.raises(polycube.Cancelled):
            call(progress)
        assert calls[-1] == calls[-2] and calls[-1][0] == stage, calls   # nothing after the cancel
        assert max(done for done, _ in calls) == stage


def test_quad_mesh_cancel_and_what_the_callback_raises():
    r = generated(seed=6, genus=0)
    with pytest.raises(polycube.Cancelled):
        polycube.quad_mesh(r["V"], r["F"], r["seams"], progress=lambda d, t: False)

    def fails(done, total):
        raise KeyError("stop %d" % done)
    with pytest.raises(KeyError, match="stop 1"):   # raised instead of Cancelled
        polycube.quad_mesh(r["V"], r["F"], r["seams"], progress=fails)


def test_propose_cancels_during_the_first_attempt():
    # A cancelling callback is asked every 0.1 s while an attempt runs: the proposal stops
    # long before its attempts would end.
    r = generated(seed=13, genus=1)
    t0 = time.perf_counter()
    full = polycube.propose(r["V"], r["F"], max_rounds=0)
    whole = time.perf_counter() - t0
    calls = []

    def progress(done, total):
        calls.append(done)
        return False
    t0 = time.perf_counter()
    with pytest.raises(polycube.Cancelled):
        polycube.propose(r["V"], r["F"], max_rounds=0, progress=progress)
    assert calls and calls[-1] <= 1 < full["attempts"]
    assert time.perf_counter() - t0 < whole


def test_ctrl_c_stops_the_cli(cli, tmp_path):
    r = generated(seed=7, genus=1)
    write_obj(tmp_path / "m.obj", r["V"], r["F"], r["seams"])
    p = subprocess.Popen([cli, "hex", str(tmp_path / "m.obj"), "--size", "0.02"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    if p.returncode == 0:
        pytest.skip("the hex mesh was done within a second")
    assert p.returncode == 130 and "interrupted" in err
