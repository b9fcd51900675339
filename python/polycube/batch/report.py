"""DIR/report.html: the batch's table with a thumbnail of each mesh's polycube and quads, and
the histogram of the scaled Jacobians of every hex of the batch."""

import html
import os
from pathlib import Path

from . import thumbnails

# (column, heading, format) of the table; the rest is in results.parquet / .csv.
TABLE = [("status", "status", "%s"), ("stopped_at", "stopped at", "%s"), ("reason", "why", "%s"),
         ("triangles", "triangles", "{:,}"), ("genus", "genus", "%d"), ("charts", "charts", "%d"),
         ("patches", "patches", "%d"), ("quads", "quads", "{:,}"), ("quads_min_sj", "quad min SJ", "%.3f"),
         ("quads_folded", "folded quads", "%d"), ("hexes", "hexes", "{:,}"), ("hex_min_sj", "hex min SJ", "%.3f"),
         ("hex_inverted", "inverted hexes", "%d"), ("attempts", "attempts", "%d"),
         ("seconds", "s", "%.1f")]
TEXT = ("status", "stopped_at", "reason")
STYLE = """body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}
td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px;text-align:right;vertical-align:middle}
td.l,th.l{text-align:left}td.l{max-width:28em}.done{background:#eef8ee}.failed{background:#fbeaea}
.timed_out{background:#fdf5e2}img{display:block}"""


def _cell(v, fmt):
    if v is None or v == "":
        return ""
    return fmt.format(v) if "{" in fmt else fmt % v


def histogram_svg(counts, width=520, height=160):
    """Bars of 20 bins of width 0.1 over [-1, 1], as the hex JSON's histogram."""
    top = max(counts) or 1
    bw = width / len(counts)
    bars = []
    for i, c in enumerate(counts):
        h = (height - 20) * c / top
        colour = "#c0392b" if i < 10 else "#2e86c1"
        bars.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s"><title>[%.1f, %.1f): %d</title></rect>'
                    % (i * bw + 1, height - 20 - h, bw - 2, h, colour, -1 + i / 10, -0.9 + i / 10, c))
    labels = "".join('<text x="%.1f" y="%d" font-size="11" text-anchor="middle">%g</text>'
                     % (i * bw * 5, height - 5, -1 + i * 0.5) for i in range(5))
    return ('<svg width="%d" height="%d" viewBox="-10 0 %d %d">%s%s</svg>'
            % (width + 20, height, width + 20, height, "".join(bars), labels))


def write(out, rows, render=True, python=None):
    """Writes out/report.html for rows (dicts, as in results.parquet); renders the thumbnails
    that are missing unless render is False. Returns the path."""
    out = Path(out)
    folders = [str(out / r["name"]) for r in rows]
    if not render:
        note = "Thumbnails were not rendered (--no-thumbnails)."
    else:
        failed = thumbnails.render(folders, python=python)
        note = "Thumbnails unavailable: %s." % failed if failed else ""
    counts = {s: sum(r["status"] == s for r in rows) for s in ("done", "failed", "timed_out")}
    hist = [0] * 20
    for r in rows:
        for i, c in enumerate(r.get("hex_histogram") or []):
            hist[i] += c
    parts = ["<!doctype html><meta charset=utf-8><title>polycube batch</title><style>%s</style>" % STYLE,
             "<h1>polycube batch: %s</h1>" % html.escape(str(out)),
             "<p>%d meshes: %d done, %d failed, %d timed out. Tables: "
             '<a href="results.csv">results.csv</a>, results.parquet.</p>'
             % (len(rows), counts["done"], counts["failed"], counts["timed_out"])]
    if note:
        parts.append('<p class="note">%s</p>' % html.escape(note))
    parts.append("<h2>Hex quality</h2>")
    if sum(hist):
        parts.append("<p>Scaled Jacobian of all %s hexes of the batch (red: inverted, below 0).</p>%s"
                     % (format(sum(hist), ","), histogram_svg(hist)))
    else:
        parts.append("<p>No hex mesh in this batch.</p>")
    parts.append('<h2>Meshes</h2><table><tr><th class="l">mesh</th><th>polycube</th><th>quads</th>%s</tr>'
                 % "".join('<th class="l">%s</th>' % h if k in TEXT else "<th>%s</th>" % h
                           for k, h, _ in TABLE))
    for r, d in zip(rows, folders):
        imgs = ""
        for png in thumbnails.THUMBNAILS.values():
            src = os.path.join(r["name"], png)
            imgs += ('<td><img src="%s" width="%d" height="%d" alt="%s"></td>'
                     % (html.escape(src), thumbnails.SIZE // 2, thumbnails.SIZE // 2, png)
                     if os.path.exists(os.path.join(d, png)) else "<td></td>")
        cells = "".join('<td class="l">%s</td>' % html.escape(_cell(r.get(k), f)) if k in TEXT
                        else "<td>%s</td>" % _cell(r.get(k), f) for k, _, f in TABLE)
        parts.append('<tr class="%s"><td class="l"><a href="%s/">%s</a></td>%s%s</tr>'
                     % (html.escape(r["status"]), html.escape(r["name"]), html.escape(r["name"]), imgs, cells))
    parts.append("</table>")
    path = out / "report.html"
    tmp = out / "report.html.tmp"
    tmp.write_text("\n".join(parts) + "\n")
    os.replace(tmp, path)
    return path
