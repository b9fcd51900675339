# The fuzz tier: every class of hostile input through the CLI and the module, table-driven (each
# case asserts the exit code or exception type and that the message names the culprit), then a
# seeded random fuzzer (mutations of examples/example.obj, option values, seam sets, arrays and
# keywords) with a small fixed budget here and a long one in bench/fuzz.py. It asserts what
# docs/errors.md promises: no signal, no hang, exit codes 0, 1 or 2 (3 is an internal error: a
# bug), only PolycubeError / ValueError / TypeError from the module, no input ever written over.

import json
import os
import random
import re
import resource
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from conftest import BUILD, ROOT  # noqa: E402

import polycube  # noqa: E402

EXAMPLE = ROOT / "examples" / "example.obj"
TIMEOUT = 120  # seconds: a run beyond it is a hang


def example_text():
    return EXAMPLE.read_text()


def run(cli, *args, **kw):
    p = subprocess.run([cli, *map(str, args)], capture_output=True, timeout=TIMEOUT, **kw)
    p.stdout, p.stderr = p.stdout.decode(), p.stderr.decode()   # what the CLI prints is UTF-8
    return p


def with_line(text, prefix, number, new):
    """text with its `number`-th line starting with `prefix` (0-based) replaced by `new`; and
    that line's 1-based number in the file."""
    lines = text.split("\n")
    hits = [i for i, line in enumerate(lines) if line.startswith(prefix)]
    lines[hits[number]] = new
    return "\n".join(lines), hits[number] + 1


def with_vertices(text, move):
    """text with each vertex line's coordinates x (3 floats) replaced by move(x)."""
    return "\n".join("v %.17g %.17g %.17g" % tuple(move([float(c) for c in line.split()[1:4]]))
                     if line.startswith("v ") else line for line in text.split("\n"))


# --------------------------------------------------------------------------------------------
# The table: bad files, bad option values, bad seams, outputs, through the CLI
# --------------------------------------------------------------------------------------------

def bad_files():
    """(id, file name, bytes, exit code, regex the message must match: the culprit)."""
    ex = example_text()
    cases = [
        ("png", "m.obj", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 1, r"m\.obj:2: binary data \(byte 0x1a at column 1\)"),
        ("nul", "m.obj", b"v 0 0 0\nv 1 0\0 0\n", 1, r"m\.obj:2: binary data \(byte 0x00 at column 6\)"),
        ("empty", "m.obj", b"", 2, r"empty_mesh.*0 vertices, 0 triangles"),
        ("comments only", "m.obj", b"# nothing here\n", 2, r"empty_mesh"),
        ("two coordinates", "m.obj", b"v 0 0 0\nv 1 2\n", 1, r"m\.obj:2: a vertex needs three coordinates"),
        ("word for a number", "m.obj", b"v 0 0 0\nv 1 2 x\n", 1, r"m\.obj:2: a vertex needs three coordinates"),
        ("two-corner face", "m.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n", 1, r"m\.obj:3: a face needs at least three"),
        ("word for an index", "m.obj", b"v 0 0 0\nf 1 2 x\n", 1, r"m\.obj:2: cannot parse 'f 1 2 x'"),
        ("index beyond 32 bits", "m.obj", b"v 0 0 0\nf 1 1 4294967299\n", 1, r"m\.obj:2: number out of range"),
        ("off header lies", "m.off", b"OFF\n2000000000 1 0\n0 0 0\n", 1, r"m\.off:2: .*cannot fit in the file"),
        ("off magic", "m.off", b"OBJ\n", 1, r"m\.off:1: not an OFF file"),
        ("off index", "m.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n", 1, r"m\.off:6: vertex index"),
    ]
    for text in ("nan", "inf", "-inf", "1e400"):
        bad, line = with_line(ex, "v ", 4, "v 1 %s 2" % text)
        cases.append(("coordinate " + text, "m.obj", bad.encode(), 2,
                      r"\[non_finite_coordinate\] .*m\.obj:%d: vertex 4 \(0-based\) .*'%s'" % (line, re.escape(text))))
    bad, line = with_line(ex, "f ", 7, "f 1 2 999999")
    cases.append(("face beyond the vertices", "m.obj", bad.encode(), 2, r"\[index_out_of_range\] .*triangles 7\b"))
    bad, line = with_line(ex, "f ", 3, "f 0 1 2")
    cases.append(("face index 0", "m.obj", bad.encode(), 2, r"\[index_out_of_range\] .*triangles 3\b"))
    bad, line = with_line(ex, "f ", 9, "")
    cases.append(("a face missing", "m.obj", bad.encode(), 2, r"\[open_mesh\]"))
    v = [line.split()[1:] for line in ex.split("\n") if line.startswith("v ")]  # as text
    f0 = next(line.split()[1:] for line in ex.split("\n") if line.startswith("f "))
    bad, _ = with_line(ex, "v ", int(f0[1]) - 1, "v " + " ".join(v[int(f0[0]) - 1]))
    cases.append(("two corners at one point", "m.obj", bad.encode(), 2, r"\[degenerate_triangle\] .*: 0\b"))
    V = polycube.read_mesh(EXAMPLE)["V"]
    centre, reach = V.mean(axis=0), np.abs(V - V.mean(axis=0)).max()
    huge = with_vertices(ex, lambda x: (np.array(x) - centre) / reach * 1.7e308)
    cases.append(("extent beyond double", "m.obj", huge.encode(), 2, r"\[coordinate_range\] .*beyond double's range"))
    far = with_vertices(ex, lambda x: [1e12 + 1e-6 * x[0], 1e-6 * x[1], 1e-6 * x[2]])
    cases.append(("tiny and far", "m.obj", far.encode(), 2, r"\[coordinate_range\] .*cannot tell"))
    return cases


@pytest.mark.parametrize("case", bad_files(), ids=lambda c: c[0])
def test_bad_files_name_the_culprit(cli, tmp_path, case):
    _, name, data, code, culprit = case
    path = tmp_path / name
    path.write_bytes(data)
    p = run(cli, "solve", path, "--json", tmp_path / "e.json")
    assert p.returncode == code, p.stderr
    assert re.search(culprit, p.stderr), p.stderr
    assert path.read_bytes() == data
    if code == 2:   # the same errors in the JSON, each with its code
        assert json.loads((tmp_path / "e.json").read_text())["errors"][0]["code"] in p.stderr
    # The module reads the same file the same way: ValueError naming the file and line, or
    # PolycubeError for a readable file whose mesh is invalid (a non-finite coordinate).
    if code == 1:
        with pytest.raises(ValueError, match=re.escape(str(path)) + r":\d+:"):
            polycube.read_mesh(path)


@pytest.mark.parametrize("ending", ["\r", "\r\n"], ids=["cr", "crlf"])
def test_line_ends_and_a_byte_order_mark_read_as_plain_text(cli, tmp_path, ending):
    ex = example_text()
    (tmp_path / "lf.obj").write_text(ex)
    (tmp_path / "other.obj").write_bytes(b"\xef\xbb\xbf" + ex.replace("\n", ending).encode())
    outs = []
    for name in ("lf", "other"):
        p = run(cli, "solve", tmp_path / (name + ".obj"), "-o", tmp_path / (name + "_cube.obj"))
        assert p.returncode == 0, p.stderr
        outs.append((tmp_path / (name + "_cube.obj")).read_bytes())
    assert outs[0] == outs[1]
    a, b = (polycube.read_mesh(tmp_path / (n + ".obj")) for n in ("lf", "other"))
    assert all(np.array_equal(a[k], b[k]) for k in ("V", "F", "seams"))


def test_missing_and_directory_inputs(cli, tmp_path):
    p = run(cli, "graph", tmp_path / "nope.obj")
    assert p.returncode == 1 and re.search(r"nope\.obj: cannot open", p.stderr), p.stderr
    p = run(cli, "graph", tmp_path)
    assert p.returncode == 1 and "is a directory" in p.stderr


@pytest.mark.parametrize("cmd,args,culprit", [
    ("quads", ["--faces", "1e9"], r"--faces needs a whole number .*'1e9'"),
    ("quads", ["--size", "-1"], r"--size needs a number .*'-1'"),
    ("quads", ["--level", "x"], r"--level .*'x'"),
    ("quads", ["--scheme", "loop"], r"--scheme needs bilinear\|catmark, not 'loop'"),
    ("quads", ["--untangle", "yes"], r"--untangle needs on\|off, not 'yes'"),
    ("hex", ["--padding", "1"], r"--padding needs on\|off, not '1'"),
    ("hex", ["--cells", "0"], r"--cells .*'0'"),
    ("solve", ["--energy", "x"], r"--energy needs planes\|nodes, not 'x'"),
    ("solve", ["--min-length", "nan"], r"--min-length .*'nan'"),
    ("propose", ["--detail", "2"], r"--detail .*'2'"),
    ("propose", ["--attempts", "1001"], r"--attempts .*'1001'"),
    ("solve", ["--frobnicate"], r"unknown option '--frobnicate'"),
    ("solve", ["-o"], r"-o needs a value"),
    ("solve", ["-o", ""], r"-o needs a file name"),
    ("frobnicate", [], r"the command needs graph\|solve.*'frobnicate'"),
])
def test_bad_option_values_name_the_option(cli, tmp_path, cmd, args, culprit):
    p = run(cli, cmd, EXAMPLE, *args)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().split("\n")) == 1 and re.search(culprit, p.stderr), p.stderr


def example_edges():
    F = polycube.read_mesh(EXAMPLE)["F"]
    return {tuple(sorted(e)) for t in F for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}


def bad_seams():
    """(id, seams file text, exit code, regex naming the culprit)."""
    m = polycube.read_mesh(EXAMPLE)
    edges = sorted(example_edges())
    far = (int(m["F"][0, 0]), int(m["F"][-1, 2]))
    assert tuple(sorted(far)) not in example_edges()
    a, b = edges[100]
    return [
        ("word", "0 x\n", 1, r"s\.txt:1: expected two vertex indices"),
        ("three numbers", "0 1\n0 1 2\n", 1, r"s\.txt:2: expected two vertex indices"),
        ("beyond 32 bits", "0 4294967297\n", 1, r"s\.txt:1: vertex index out of range"),
        ("binary", "0 1\n\x01\x02\n", 1, r"s\.txt:2: binary data"),
        ("beyond the vertices", "0 999999\n", 2, r"\[index_out_of_range\] 1 seam edge"),
        ("negative", "-1 0\n", 2, r"\[index_out_of_range\]"),
        ("not an edge", "%d %d\n" % far, 2, r"\[seam_not_mesh_edge\].*\b%d\b.*\b%d\b" % far),
        ("a lone edge", "%d %d\n" % (a, b), 2, r"\[bad_seam_valence\]"),
    ]


@pytest.mark.parametrize("case", bad_seams(), ids=lambda c: c[0])
def test_bad_seams_name_the_culprit(cli, tmp_path, case):
    _, text, code, culprit = case
    (tmp_path / "s.txt").write_text(text)
    p = run(cli, "graph", EXAMPLE, "--seams", tmp_path / "s.txt")
    assert p.returncode == code, p.stderr
    assert re.search(culprit, p.stderr), p.stderr


def test_outputs_overwrite_an_input_only_with_force(cli, tmp_path):
    mesh = tmp_path / "m.obj"
    mesh.write_text(example_text())
    before = mesh.read_bytes()
    p = run(cli, "propose", mesh, "-o", mesh)
    assert p.returncode == 1 and "would overwrite" in p.stderr and "--force" in p.stderr
    assert mesh.read_bytes() == before
    p = run(cli, "propose", mesh, "-o", mesh, "--force")
    assert p.returncode == 0, p.stderr
    after = polycube.read_mesh(mesh)   # the proposal's mesh: the same triangles, its own seams
    assert np.array_equal(after["F"], polycube.read_mesh(EXAMPLE)["F"]) and len(after["seams"]) > 0
    assert sorted(os.listdir(tmp_path)) == ["m.obj"]   # no temporary left behind
    p = run(cli, "solve", mesh, "-o", tmp_path / "x", "--json", tmp_path / "x", "--force")
    assert p.returncode == 1 and "would overwrite" in p.stderr   # two outputs in one file: never


def test_a_failed_write_leaves_the_old_file_and_no_temporary(cli, tmp_path):
    out = tmp_path / "quads.obj"
    out.write_text("the old file\n")
    json_out = tmp_path / "q.json"
    json_out.write_text("{}\n")

    def small_files():   # writes beyond 64 kB fail (EFBIG), as on a full disk
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 16, 1 << 16))
    p = subprocess.run([cli, "quads", str(EXAMPLE), "-o", str(out)], capture_output=True, text=True,
                       timeout=TIMEOUT, preexec_fn=small_files)
    assert p.returncode == 1 and re.search(r"quads\.obj: write failed", p.stderr), p.stderr
    assert out.read_text() == "the old file\n"
    assert sorted(os.listdir(tmp_path)) == ["q.json", "quads.obj"]
    p = run(cli, "quads", EXAMPLE, "-o", tmp_path / "no" / "such" / "dir.obj")
    assert p.returncode == 1 and "cannot write" in p.stderr


# --------------------------------------------------------------------------------------------
# The table through the module: bad arrays, keywords and paths
# --------------------------------------------------------------------------------------------

def module_cases():
    """(id, call, exception type, regex naming the culprit)."""
    m = polycube.read_mesh(EXAMPLE)
    V, F, S = m["V"], m["F"], m["seams"]
    nan = V.copy()
    nan[5, 1] = np.nan
    wide = F.astype(np.int64)
    wide[0, 0] += 2 ** 32
    return [
        ("V wrong shape", lambda: polycube.solve(V[:, :2], F, S), ValueError, r"V must have shape \(n, 3\)"),
        ("V strings", lambda: polycube.solve(V.astype(str), F, S), TypeError, r"V must be an array of real numbers, not <U"),
        ("V complex", lambda: polycube.solve(V + 1j, F, S), TypeError, r"V must be an array of real numbers, not complex"),
        ("V None", lambda: polycube.validate(None, F, S), TypeError, r"V must be an array of real numbers, not NoneType"),
        ("V nan", lambda: polycube.solve(nan, F, S), polycube.PolycubeError, r"vertex 5 is at"),
        ("F floats", lambda: polycube.solve(V, F + 0.5, S), TypeError, r"F must be an integer array, not float64"),
        ("F beyond 32 bits", lambda: polycube.solve(V, wide, S), ValueError, r"F holds an index beyond 32 bits"),
        ("F ragged", lambda: polycube.validate(V, [[0, 1, 2], [0, 1]], S), TypeError, r"F must be an integer array"),
        ("seams shape", lambda: polycube.solve(V, F, S[:, :1]), ValueError, r"seams must have shape \(n, 2\)"),
        ("size a string", lambda: polycube.quad_mesh(V, F, S, size="big"), TypeError, r"size must be a number, not str"),
        ("size a bool", lambda: polycube.quad_mesh(V, F, S, size=True), TypeError, r"size must be a number, not bool"),
        ("faces a float", lambda: polycube.quad_mesh(V, F, S, faces=2.5), TypeError, r"faces must be an integer, not float"),
        ("faces too big", lambda: polycube.quad_mesh(V, F, S, faces=10 ** 20), ValueError, r"faces must be an integer in"),
        ("level a string", lambda: polycube.quad_mesh(V, F, S, level="1"), TypeError, r"level must be an integer, not str"),
        ("scheme a number", lambda: polycube.quad_mesh(V, F, S, scheme=1), TypeError, r"scheme must be a string, not int"),
        ("untangle an int", lambda: polycube.quad_mesh(V, F, S, untangle=1), TypeError, r"untangle must be True or False, not int"),
        ("padding a string", lambda: polycube.hex_mesh(V, F, S, padding="on"), TypeError, r"padding must be True or False"),
        ("cells a list", lambda: polycube.hex_mesh(V, F, S, cells=[3]), TypeError, r"cells must be an integer, not list"),
        ("progress not callable", lambda: polycube.quad_mesh(V, F, S, progress=5), TypeError, r"progress must be callable"),
        ("min_length a string", lambda: polycube.solve(V, F, S, min_length="x"), TypeError, r"min_length must be a number"),
        ("lengths not pairs", lambda: polycube.solve(V, F, S, lengths=[("a", 1)]), TypeError, r"lengths must be a list of \(arc, length\)"),
        ("separations not triples", lambda: polycube.solve(V, F, S, separations=[1]), TypeError, r"separations must be"),
        ("frame not a dict", lambda: polycube.solve(V, F, S, frame=[1]), TypeError, r"frame must be a dict"),
        ("frame scale a string", lambda: polycube.solve(V, F, S, frame=dict(rotation=np.eye(3), scale="1", translation=[0, 0, 0])),
         TypeError, r"frame\['scale'\] must be a number"),
        ("fit_rotation a string", lambda: polycube.solve(V, F, S, fit_rotation="no"), TypeError, r"fit_rotation must be True or False"),
        ("unknown keyword", lambda: polycube.solve(V, F, S, min_lenght=0.1), TypeError, r"min_lenght"),
        ("detail a string", lambda: polycube.propose(V, F, detail="high"), TypeError, r"detail must be a number, not str"),
        ("attempts a float", lambda: polycube.propose(V, F, attempts=2.0), TypeError, r"attempts must be an integer"),
        ("max_area a string", lambda: polycube.fill_small_handles(V, F, max_area="x"), TypeError, r"max_area must be a number"),
        ("max_errors negative", lambda: polycube.validate(V, F, S, max_errors=-1), ValueError, r"max_errors must be >= 0"),
        ("path a number", lambda: polycube.read_mesh(5), TypeError, r"path must be a path"),
        ("path missing", lambda: polycube.read_mesh("/no/such.obj"), ValueError, r"/no/such\.obj: cannot open"),
        ("hex path bad suffix", lambda: polycube.write_hex_mesh("/tmp/x.txt", V, np.zeros((0, 8), int)), ValueError, r"\.mesh or \.vtk"),
    ]


@pytest.mark.parametrize("case", module_cases(), ids=lambda c: c[0])
def test_module_errors_name_the_argument(case):
    _, call, kind, culprit = case
    with pytest.raises(kind, match=culprit):
        call()


def test_solution_keywords_name_the_argument():
    m = polycube.read_mesh(EXAMPLE)
    s = polycube.solve(m["V"], m["F"], m["seams"])
    for call, kind, culprit in (
            (lambda: s.parameterize(relax="yes"), TypeError, r"relax must be True or False"),
            (lambda: s.parameterize(relax_iterations=1.5), TypeError, r"relax_iterations must be an integer"),
            (lambda: s.parameterize(coefficients="x"), TypeError, r"coefficients must be a vector"),
            (lambda: s.quad_mesh(size="x"), TypeError, r"size must be a number"),
            (lambda: s.hex_mesh(cells=1.5), TypeError, r"cells must be an integer")):
        with pytest.raises(kind, match=culprit):
            call()


# --------------------------------------------------------------------------------------------
# Any scale: power-of-two normalization inside, results equal up to the scale
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("scale", [1e-150, 1e150])
def test_any_finite_scale_gives_the_results_of_the_unscaled_mesh(cli, tmp_path, scale):
    m = polycube.read_mesh(EXAMPLE)
    V, F, S = m["V"], m["F"], m["seams"]
    s1, s2 = polycube.solve(V, F, S), polycube.solve(V * scale, F, S)
    assert s2.valid and s2.patches == s1.patches and s2.dimension == s1.dimension
    assert np.allclose(s2.node_positions, s1.node_positions, rtol=0, atol=1e-9)
    assert s2.scale == pytest.approx(s1.scale * scale, rel=1e-9)
    assert np.allclose(s2.translation, s1.translation * scale, rtol=1e-9, atol=0)
    # The pulled-back quads agree to round-off; their untangling's max-min moves amplify the
    # input's rounding (V * 1e150 is no exact scaling) on a few vertices, not its figures.
    q1, q2 = s1.quad_mesh(size=0.1, untangle=False), s2.quad_mesh(size=0.1, untangle=False)
    assert np.array_equal(q1["Q"], q2["Q"])
    assert np.allclose(q2["V"] / scale, q1["V"], rtol=0, atol=1e-9 * s1.scale)
    q1, q2 = s1.quad_mesh(size=0.1), s2.quad_mesh(size=0.1)
    assert np.array_equal(q1["Q"], q2["Q"]) and q2["inverted"] == q1["inverted"] == 0
    assert q2["min_scaled_jacobian"] == pytest.approx(q1["min_scaled_jacobian"], rel=1e-6)
    p1, p2 = s1.parameterize(), s2.parameterize()
    assert np.allclose(p2["V"], p1["V"], atol=1e-9) and np.allclose(p2["V_mesh"] / scale, p1["V_mesh"], atol=1e-9 * s1.scale)
    assert polycube.validate(V * scale, F, S)["ok"]
    # The CLI: the same polycube, in the mesh's frame.
    path = tmp_path / "scaled.obj"
    with open(path, "w") as f:
        f.writelines("v %.17g %.17g %.17g\n" % tuple(v) for v in V * scale)
        f.writelines("f %d %d %d\n" % tuple(t + 1) for t in F)
        f.writelines("l %d %d\n" % tuple(e + 1) for e in S)
    p = run(cli, "quads", path, "--size", "0.1", "-o", tmp_path / "q.obj", "--json", tmp_path / "q.json")
    assert p.returncode == 0, p.stderr
    j = json.loads((tmp_path / "q.json").read_text())
    assert j["scale"] == pytest.approx(s1.scale * scale, rel=1e-9) and j["quads"]["faces"] == len(q1["Q"])
    assert polycube.read_mesh(tmp_path / "q.obj")["F"].shape == (2 * len(q1["Q"]), 3)


@pytest.mark.parametrize("exponent", [-600, 40, 600])
def test_a_power_of_two_scale_gives_the_same_bits_scaled(exponent):
    # Scaling by 2^k is exact, and so is every stage under it: the same results bit for bit.
    m = polycube.read_mesh(EXAMPLE)
    V, F, S = m["V"], m["F"], m["seams"]
    s1, s2 = polycube.solve(V, F, S), polycube.solve(np.ldexp(V, exponent), F, S)
    assert np.array_equal(s2.node_positions, s1.node_positions) and s2.scale == np.ldexp(s1.scale, exponent)
    q1, q2 = s1.quad_mesh(size=0.1), s2.quad_mesh(size=0.1)
    assert np.array_equal(q2["V"], np.ldexp(q1["V"], exponent)) and np.array_equal(q2["Q"], q1["Q"])


# --------------------------------------------------------------------------------------------
# The seeded random fuzzer
# --------------------------------------------------------------------------------------------

WEIRD_NUMBERS = ["nan", "-nan", "inf", "-inf", "1e400", "-1e400", "1e-400", "0", "-0", "1e308", "1e-310",
                 "0x1p3", "1e", "--1", "+", "1,5", "1.5.5", "", "9" * 40, "-2147483649", "4294967297"]


def scaled_token(token, factor):
    try:
        return "%.17g" % (float(token) * factor)
    except ValueError:
        return token


def mutate_obj(text, rng):
    """The OBJ text with 1 to 4 random mutations, as bytes."""
    lines = text.split("\n")
    for _ in range(rng.randint(1, 4)):
        kind = rng.randrange(10)
        i = rng.randrange(len(lines))
        if kind == 0:
            del lines[i]
        elif kind == 1:
            lines.insert(i, lines[rng.randrange(len(lines))])
        elif kind == 2:
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif kind in (3, 4):   # a token replaced by a weird number or index
            words = lines[i].split(" ")
            if len(words) > 1:
                words[rng.randrange(1, len(words))] = rng.choice(WEIRD_NUMBERS + [str(rng.randint(-5, 7000))])
                lines[i] = " ".join(words)
        elif kind == 5:
            lines[i] = rng.choice(["f", "l", "v", "vt", "o", "#", "g"]) + lines[i][1:]
        elif kind == 6:   # the vertices scaled (what earlier mutations made no number stays)
            factor = rng.choice([1e-200, 1e-30, 1e30, 1e200, -1.0])
            lines = [" ".join(scaled_token(x, factor) for x in l.split(" ")) if l.startswith("v ") else l
                     for l in lines]
        elif kind == 7:   # truncated
            lines = lines[:i]
    data = "\n".join(lines).encode()
    kind = rng.randrange(6)
    if kind == 0 and data:   # random bytes
        at = rng.randrange(len(data))
        data = data[:at] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 8))) + data[at:]
    elif kind == 1:
        data = data.replace(b"\n", rng.choice([b"\r", b"\r\n", b"\n\n"]))
    elif kind == 2:
        data = b"\xef\xbb\xbf" + data
    return data


OPTION_VALUES = {
    "--size": ["0.1", "0.3", "1e-7", "-1", "nan", "abc", "1e308", "0x10", "1"],
    "--faces": ["200", "0", "1e9", "-5", "2147483648", "2147483647"],
    "--level": ["0", "1", "9", "-1", "x", "8"],
    "--detail": ["0", "1", "0.5", "2", "nan"],
    "--attempts": ["1", "2", "0", "1001"],
    "--min-length": ["0.01", "0.5", "1e-13", "inf"],
    "--length-floor": ["0", "0.3", "1", "-0.1"],
    "--energy": ["planes", "nodes", "x"],
    "--scheme": ["bilinear", "catmark", ""],
    "--untangle": ["on", "off", "1"],
    "--padding": ["on", "off", "yes"],
    "--cells": ["50", "0", "2147483647", "1e3"],
    "--handle-area": ["0.002", "0", "1", "0.5"],
}
COMMANDS = ["graph", "solve", "solve", "param", "quads", "propose", "hex"]


def random_seams(rng, edges, num_vertices):
    kind = rng.randrange(3)
    if kind == 0:
        pairs = rng.sample(edges, rng.randint(1, 60))
    elif kind == 1:
        pairs = [(rng.randrange(-2, num_vertices + 3), rng.randrange(num_vertices)) for _ in range(rng.randint(1, 20))]
    else:
        pairs = [tuple(e) for e in polycube.read_mesh(EXAMPLE)["seams"]]
        rng.shuffle(pairs)
        pairs = pairs[:rng.randrange(len(pairs) + 1)] + rng.sample(edges, rng.randint(0, 5))
    return "".join("%d %d\n" % p for p in pairs)


def fuzz_cli_case(cli, tmp_path, rng, edges, num_vertices):
    """One random CLI run; returns a description of what went wrong, or None."""
    mesh = tmp_path / rng.choice(["m.obj", "m.OBJ", "m.off"])
    data = mutate_obj(example_text(), rng) if mesh.suffix != ".off" else mutate_off(rng)
    mesh.write_bytes(data)
    inputs = {mesh: data}
    cmd = rng.choice(COMMANDS)
    args = [cmd, mesh]
    if rng.random() < 0.3:
        seams = tmp_path / "s.txt"
        seams.write_text(random_seams(rng, edges, num_vertices))
        inputs[seams] = seams.read_bytes()
        args += ["--seams", seams]
    for option in rng.sample(sorted(OPTION_VALUES), rng.randint(0, 3)):
        args += [option, rng.choice(OPTION_VALUES[option])]
    if cmd == "hex":
        args += ["--size", "0.3"]   # small, so that a valid mesh meshes in seconds
    if rng.random() < 0.3:
        args.append(rng.choice(["--propose", "--fill-handles", "--force"]))
    out = rng.choice([tmp_path / "out.obj", tmp_path / "out.mesh", mesh])
    if rng.random() < 0.7:
        args += ["-o", out]
    args += ["--json", tmp_path / "out.json"]
    try:
        p = run(cli, *args)
    except subprocess.TimeoutExpired:
        return "hang: %s" % args
    forced = "--force" in args
    if p.returncode not in (0, 1, 2):
        return "exit %d (%s): %s\n%s" % (p.returncode, signal.Signals(-p.returncode).name if p.returncode < 0 else "",
                                         args, p.stderr[-2000:])
    for path, before in inputs.items():
        if path.read_bytes() != before and not (forced and path == out):
            return "input %s written over: %s" % (path, args)
    leftovers = [n for n in os.listdir(tmp_path) if n.startswith(".")]
    if leftovers:
        return "temporaries left: %s after %s" % (leftovers, args)
    return None


def mutate_off(rng):
    m = polycube.read_mesh(EXAMPLE)
    text = "OFF\n%d %d 0\n" % (len(m["V"]), len(m["F"]))
    text += "".join("%.17g %.17g %.17g\n" % tuple(v) for v in m["V"])
    text += "".join("3 %d %d %d\n" % tuple(t) for t in m["F"])
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(lines))
        words = lines[i].split(" ")
        words[rng.randrange(len(words))] = rng.choice(WEIRD_NUMBERS + [str(rng.randint(-3, 7000))])
        lines[i] = " ".join(words)
    return "\n".join(lines).encode()


def fuzz_cli(cli, tmp_path, seed, cases):
    rng = random.Random(seed)
    edges = sorted(example_edges())
    n = len(polycube.read_mesh(EXAMPLE)["V"])
    failures = []
    for k in range(cases):
        case_dir = tmp_path / ("case%d" % k)
        case_dir.mkdir()
        failure = fuzz_cli_case(cli, case_dir, rng, edges, n)
        if failure:
            failures.append("seed %d case %d: %s" % (seed, k, failure))
    return failures


def test_random_cli_inputs_never_crash_hang_or_overwrite(cli, tmp_path):
    assert fuzz_cli(cli, tmp_path, seed=1, cases=40) == []


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4])
def test_random_cli_inputs_longer(cli, tmp_path, seed):
    assert fuzz_cli(cli, tmp_path, seed=seed, cases=60) == []


# The module: random arrays and keywords, in a child process (a crash must not take pytest down).
ALLOWED = (polycube.PolycubeError, ValueError, TypeError)


def random_module_call(rng, V, F, S):
    """A random call of the module and its description."""
    V, F, S = V.copy(), F.copy(), S.copy()
    for _ in range(rng.randint(0, 3)):
        kind = rng.randrange(9)
        if kind == 0 and V.shape[1:] == (3,) and len(V) and V.dtype.kind == "f":
            V[rng.randrange(len(V)), rng.randrange(3)] = rng.choice([np.nan, np.inf, -np.inf, 1e308, 5e-324])
        elif kind == 1:
            V = V * rng.choice([1e-300, 1e-100, 1e100, 1e300, -1.0, 0.0])
        elif kind == 2 and F.shape[1:] == (3,) and len(F) and F.dtype.kind == "i":
            F[rng.randrange(len(F)), rng.randrange(3)] = rng.choice([-1, len(V), 2 ** 31 - 1, 0])
        elif kind == 3 and len(F) > 1:
            F = F[rng.sample(range(len(F)), rng.randrange(1, len(F)))]
        elif kind == 4:
            n = max(len(V), 1)
            S = np.array([(rng.randrange(-2, n + 2), rng.randrange(n)) for _ in range(rng.randint(0, 30))],
                         dtype=rng.choice([np.int32, np.int64])).reshape(-1, 2)
        elif kind == 5:
            V = rng.choice([V[:, :2], V.astype(np.float32), V.astype(np.int64), V[:0], V.T.copy()])
        elif kind == 6:
            F = rng.choice([F.astype(np.float64), F.astype(np.uint8), F[:, ::-1].copy(), F[:0], F.astype(np.int64) + 2 ** 32])
        elif kind == 7 and len(F) > 0:
            F[rng.randrange(len(F))] = F[rng.randrange(len(F))]
        elif kind == 8:
            S = rng.choice([S[:, :1], S.astype(np.float64), np.zeros((0, 2), np.int32)])
    kw = {}
    pool = {"size": [0.1, 0.3, -1.0, 1e-9, "x", None, np.float64(0.2)], "faces": [100, 0, -1, 2 ** 40, 1.5],
            "level": [0, 1, 9, "1"], "untangle": [True, False, 1], "scheme": ["bilinear", "catmark", "loop"],
            "min_length": [0.01, 0.0, -1.0, np.nan, "x"], "length_floor": [0.0, 0.3, 2.0, np.inf],
            "lengths": [[(0, 0.3)], [(999, 0.3)], [(0, np.nan)], [(0, 1e300)], "x"],
            "separations": [[(0, 1, 0.01)], [(0, 0, 0.01)], [(-1, 2, 0.5)], [(0, 1, -np.inf)]],
            "energy": ["planes", "nodes", "x"], "max_rounds": [0, 16, -1, 10 ** 10]}
    what = rng.choice(["validate", "solve", "quad_mesh", "hex_mesh", "propose", "fill", "param"])
    if what in ("solve", "quad_mesh", "hex_mesh", "param"):
        for key in rng.sample(["min_length", "length_floor", "lengths", "separations", "energy", "max_rounds"], rng.randint(0, 2)):
            kw[key] = rng.choice(pool[key])
    mesher = {}
    if what == "quad_mesh":
        for key in rng.sample(["size", "faces", "level", "untangle", "scheme"], rng.randint(0, 2)):
            mesher[key] = rng.choice(pool[key])
        if "faces" not in mesher and not isinstance(mesher.get("size"), float):
            mesher["size"] = 0.15
        if "faces" in mesher:
            mesher.pop("size", None)
    if what == "hex_mesh":
        mesher["size"] = rng.choice([0.3, 0.4, -1.0, "x"])
    description = "%s(V %s %s, F %s %s, seams %s, %s, %s)" % (what, V.shape, V.dtype, F.shape, F.dtype, S.shape, kw, mesher)

    def call():
        if what == "validate":
            return polycube.validate(V, F, S)
        if what == "propose":
            return polycube.propose(V, F, attempts=rng.choice([1, 2]), detail=rng.choice([0.0, 0.5, 1.0, 2.0]))
        if what == "fill":
            return polycube.fill_small_handles(V, F, max_area=rng.choice([1e-3, 0.5, 1.0, 0.0]))
        if what == "param":
            return polycube.solve(V, F, S, **kw).parameterize()
        return getattr(polycube, what)(V, F, S, **mesher, **kw)
    return call, description


def fuzz_module(seed, cases):
    """Failures of `cases` random module calls: an exception other than ALLOWED."""
    rng = random.Random(seed)
    m = polycube.read_mesh(EXAMPLE)
    failures = []
    for k in range(cases):
        call, description = random_module_call(rng, m["V"], m["F"], m["seams"])
        try:
            call()
        except ALLOWED:
            pass
        except Exception as e:  # noqa: BLE001  (what the fuzzer is after)
            failures.append("seed %d case %d: %s raised %s: %s" % (seed, k, description, type(e).__name__, e))
    return failures


def module_in_child(seed, cases):
    p = subprocess.run([sys.executable, __file__, "module", str(seed), str(cases)], capture_output=True, text=True,
                       timeout=20 * TIMEOUT, env=dict(os.environ, POLYCUBE_BUILD_DIR=str(BUILD)))
    assert p.returncode == 0, "child exit %d\n%s\n%s" % (p.returncode, p.stdout[-3000:], p.stderr[-3000:])


def test_random_module_calls_raise_only_input_errors():
    module_in_child(seed=1, cases=40)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
def test_random_module_calls_longer(seed):
    module_in_child(seed=seed, cases=100)


if __name__ == "__main__":   # the child: python test_fuzz.py module SEED CASES
    failures = fuzz_module(int(sys.argv[2]), int(sys.argv[3]))
    print("\n".join(failures))
    sys.exit(1 if failures else 0)
