"""The batch's tables: one row per mesh, from DIR/<name>/result.json, as DIR/results.parquet
and DIR/results.csv (each written under a temporary name, then renamed)."""

import csv
import json
import os
from pathlib import Path

# (column, Arrow type name): the order of both tables.
COLUMNS = [
    ("name", "string"), ("input", "string"), ("status", "string"), ("stopped_at", "string"),
    ("reason", "string"), ("error_code", "string"), ("attempts", "int64"), ("worker", "string"),
    ("started", "string"), ("seconds", "float64"),
    ("propose_s", "float64"), ("solve_s", "float64"), ("param_s", "float64"),
    ("quads_s", "float64"), ("hex_s", "float64"),
    ("triangles", "int64"), ("vertices", "int64"), ("reoriented", "bool"),
    ("charts", "int64"), ("layout_valid", "bool"), ("maps", "bool"), ("propose_attempts", "int64"),
    ("nodes", "int64"), ("arcs", "int64"), ("patches", "int64"), ("genus", "int64"),
    ("dimension", "int64"), ("polycube_valid", "bool"),
    ("param_inverted", "int64"), ("dirichlet_mean", "float64"),
    ("quads", "int64"), ("quads_irregular", "int64"), ("quads_min_sj", "float64"),
    ("quads_mean_sj", "float64"), ("quads_inverted", "int64"), ("quads_folded", "int64"),
    ("quads_crushed", "int64"), ("quads_hausdorff", "float64"),
    ("hexes", "int64"), ("hex_min_sj", "float64"), ("hex_mean_sj", "float64"),
    ("hex_inverted", "int64"), ("hex_crushed", "int64"), ("hex_boundary_folded", "int64"),
    ("hex_hausdorff", "float64"),
    ("hex_histogram", "list<int64>"),
    ("steps", "string"), ("faces", "int64"), ("size", "float64"), ("cells", "int64"),
    ("timeout", "float64"), ("memory_limit", "float64"), ("hex_format", "string"),
    ("creases", "float64"),
]


def read_row(out, name):
    """The recorded row of a mesh, or None."""
    try:
        with open(Path(out) / name / "result.json") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def finished(job, row):
    """Whether a recorded row answers the job: the same file and meshing options, and for a
    mesh that failed or timed out also the same limits (a larger timeout tries again)."""
    return (row is not None and row.get("key") == job.key()
            and (row["status"] == "done" or row.get("limits") == job.options.limits()))


def _replace(path, write):
    tmp = Path(str(path) + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def write_tables(out, rows):
    """results.parquet and results.csv of rows (dicts), in that order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    def arrow(t):
        return pa.list_(pa.int64()) if t == "list<int64>" else getattr(pa, {"bool": "bool_"}.get(t, t))()
    schema = pa.schema([(c, arrow(t)) for c, t in COLUMNS])
    table = pa.Table.from_pylist([{c: r.get(c) for c, _ in COLUMNS} for r in rows], schema=schema)
    _replace(Path(out) / "results.parquet", lambda p: pq.write_table(table, p))

    def cell(v):
        if v is None:
            return ""
        return " ".join(map(str, v)) if isinstance(v, list) else v

    def write_csv(p):
        with open(p, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow([c for c, _ in COLUMNS])
            w.writerows([cell(r.get(c)) for c, _ in COLUMNS] for r in rows)
    _replace(Path(out) / "results.csv", write_csv)
