"""The CAD table: every part of tests/cad/make_parts.py through the command line (propose, then
hex and quads), each output judged by the independent checks of tests/python/mesh_checks.py, with
the wall time and peak memory of each whole command.

    python bench/cad_table.py [--parts DIR] [--only NAME ...] [--cells 4000] [--faces 4000]
                              [--creases DEG] [--json OUT.json]

Parts missing from DIR are generated there first (gmsh). The table is Markdown, for the README.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "cad"), str(ROOT / "tests" / "python")]
import make_parts  # noqa: E402
import mesh_checks  # noqa: E402


def run(cmd: list[str]) -> dict:
    """Runs a command; its exit code, wall time (s) and peak resident memory (MiB). GNU time
    measures the memory: a child forked from this Python would inherit its high-water mark."""
    with tempfile.NamedTemporaryFile("r") as rss:
        t0 = time.perf_counter()
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name, *cmd],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wall = time.perf_counter() - t0
        kib = rss.read().split()
    return {"rc": p.returncode, "s": wall, "mib": int(kib[-1]) / 1024 if kib else float("nan"),
            "stderr": p.stderr.strip()}


def read_mesh(path: Path):
    import meshio
    m = meshio.read(path)
    return m.points[:, :3], m.cells_dict["triangle"]


def part_row(cli: str, part: Path, out: Path, cells: int, faces: int, creases: float) -> dict:
    name = part.stem
    row = {"part": name}
    V, F = read_mesh(part)
    row["triangles"] = len(F)
    row["genus"] = (2 - (len(V) - len(F) * 3 // 2 + len(F))) // 2
    seams = out / f"{name}.seams.obj"
    r = run([cli, "propose", str(part), "-o", str(seams), "--json", str(out / f"{name}.propose.json")])
    row["propose_s"] = r["s"]
    p = json.loads((out / f"{name}.propose.json").read_text())
    row["charts"], row["valid"], row["through"] = p.get("charts"), p.get("valid"), p.get("maps")
    if r["rc"] != 0:
        row["error"] = r["stderr"].splitlines()[0] if r["stderr"] else f"exit {r['rc']}"
        return row
    hexes = out / f"{name}.mesh"
    r = run([cli, "hex", str(seams), "--cells", str(cells), "-o", str(hexes),
             "--json", str(out / f"{name}.hex.json")])
    row["hex_s"], row["hex_mib"] = r["s"], r["mib"]
    if r["rc"] == 0:
        row.update({f"hex_{k}": v for k, v in mesh_checks.check_hexes(str(hexes), V, F).items()})
    else:
        row["hex_error"] = r["stderr"].splitlines()[0] if r["stderr"] else f"exit {r['rc']}"
    quads = out / f"{name}.quads.obj"
    r = run([cli, "quads", str(seams), "--faces", str(faces), "--creases", str(creases),
             "-o", str(quads), "--json", str(out / f"{name}.quads.json")])
    row["quads_s"] = r["s"]
    if r["rc"] == 0:
        row.update({f"quad_{k}": v for k, v in mesh_checks.check_quads(str(quads), V, F).items()})
    else:
        row["quad_error"] = r["stderr"].splitlines()[0] if r["stderr"] else f"exit {r['rc']}"
    return row


def markdown(rows: list[dict]) -> str:
    head = ("| part | triangles | genus | charts | hexes | inverted | hex min SJ | hex mean SJ "
            "| boundary min SJ | hex s | MiB | quads | folded | quad min SJ |\n|---|" + "---:|" * 13)
    lines = [head]
    for r in rows:
        def f(k, fmt="{}"):
            return fmt.format(r[k]) if k in r else "–"
        lines.append(
            f"| {r['part']} | {r['triangles']:,} | {r['genus']} | {f('charts')} | {f('hex_hexes', '{:,}')} "
            f"| {f('hex_inverted')} | {f('hex_min_sj', '{:.3f}')} | {f('hex_mean_sj', '{:.3f}')} "
            f"| {f('hex_boundary_min_sj', '{:.3f}')} | {f('hex_s', '{:.1f}')} | {f('hex_mib', '{:.0f}')} | {f('quad_quads', '{:,}')} "
            f"| {f('quad_folded')} | {f('quad_min_sj', '{:.3f}')} |")
        for k in ("error", "hex_error", "quad_error"):
            if k in r:
                lines.append(f"|  ↳ {k}: {r[k]} |" + " |" * 13)
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default=str(ROOT / "build" / "cad"))
    ap.add_argument("--out", default=str(ROOT / "build" / "cad_out"))
    ap.add_argument("--only", nargs="*", help="parts of make_parts.py")
    ap.add_argument("--meshes", nargs="*", help="other meshes (OBJ, OFF) instead of the parts")
    ap.add_argument("--cells", type=int, default=4000)
    ap.add_argument("--faces", type=int, default=4000)
    ap.add_argument("--creases", type=float, default=0, help="quads' --creases (0: off)")
    ap.add_argument("--json")
    a = ap.parse_args()
    cli = str(Path(os.environ.get("POLYCUBE_BUILD_DIR", ROOT / "build")) / "polycube")
    parts, out = Path(a.parts), Path(a.out)
    parts.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    names = a.only or [n for n, p in make_parts.PARTS.items() if not p.extra]
    paths = [Path(m) for m in a.meshes] if a.meshes else [parts / f"{n}.obj" for n in names]
    rows = []
    for path in paths:
        if not path.exists():
            make_parts.build(path.stem, str(path))
        rows.append(part_row(cli, path, out, a.cells, a.faces, a.creases))
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    print(markdown(rows))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
