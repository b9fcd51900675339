"""The meshes of a batch: mesh files, folders of them and manifests, each mesh with its options
and a name unique in the batch (its folder under the output)."""

import argparse
import dataclasses
import hashlib
import json
import os
import re
import shlex
from pathlib import Path
from typing import Optional, Tuple

STEPS = ("propose", "solve", "param", "quads", "hex")
MESH_SUFFIXES = (".obj", ".off", ".ply", ".stl")


@dataclasses.dataclass(frozen=True)
class Options:
    """What is made of one mesh. Steps run in pipeline order, each the CLI command of that
    name; faces / size are the quads' (size also the hexes' when cells is not given)."""
    steps: Tuple[str, ...] = STEPS
    faces: Optional[int] = None          # about this many quads
    size: Optional[float] = None         # cell size, fraction of the diagonal
    cells: Optional[int] = None          # about this many hex surface cells
    timeout: Optional[float] = None      # seconds for the whole mesh; None: no limit
    memory_limit: Optional[float] = None  # GB of address space per step; None: no limit
    hex_format: str = "mesh"             # hex.mesh (MEDIT) or hex.vtk
    creases: float = 0                   # the quads' --creases (degrees; 0: off)

    def __post_init__(self):
        steps = tuple(self.steps.split(",")) if isinstance(self.steps, str) else tuple(self.steps)
        unknown = [s for s in steps if s not in STEPS]
        if unknown or not steps:
            raise ValueError("steps must be some of %s, not %r" % (",".join(STEPS), ",".join(steps)))
        object.__setattr__(self, "steps", tuple(s for s in STEPS if s in steps))
        if self.faces is not None and self.size is not None:
            raise ValueError("give faces or size, not both")
        for key in ("faces", "cells"):
            v = getattr(self, key)
            if v is not None and (not isinstance(v, int) or v < 1):
                raise ValueError("%s must be a whole number >= 1, not %r" % (key, v))
        for key in ("size", "timeout", "memory_limit"):
            v = getattr(self, key)
            if v is not None and not (isinstance(v, (int, float)) and v > 0):
                raise ValueError("%s must be a number > 0, not %r" % (key, v))
        if self.hex_format not in ("mesh", "vtk"):
            raise ValueError("hex_format must be mesh or vtk, not %r" % self.hex_format)
        if not (isinstance(self.creases, (int, float)) and 0 <= self.creases < 180):
            raise ValueError("creases must be an angle in [0, 180) degrees, not %r" % self.creases)

    def meshing(self):
        """The options that decide the outputs (not the limits). creases only when set, so that
        the runs before it existed resume as they were."""
        d = {"steps": list(self.steps), "faces": self.faces, "size": self.size,
             "cells": self.cells, "hex_format": self.hex_format}
        if self.creases:
            d["creases"] = self.creases
        return d

    def limits(self):
        return {"timeout": self.timeout, "memory_limit": self.memory_limit}


@dataclasses.dataclass(frozen=True)
class Job:
    """One mesh: its name in the batch, its file and its options."""
    name: str
    path: str
    options: Options

    def key(self):
        """Same key, same outputs: the file (path, size, time) and the meshing options."""
        try:
            st = os.stat(self.path)
            stamp = [st.st_size, st.st_mtime_ns]
        except OSError:
            stamp = None
        text = json.dumps([self.path, stamp, self.options.meshing()], sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()


def add_mesh_options(parser, default=None):
    """The options a manifest line may also give (default=argparse.SUPPRESS there, so only
    what the line says overrides the run's)."""
    parser.add_argument("--steps", default=default,
                        help="comma-separated, of %s (default all)" % ",".join(STEPS))
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--faces", type=int, default=default, help="about N quads")
    size.add_argument("--size", type=float, default=default,
                      help="cell size h, fraction of the diagonal (quads, and hexes without --cells)")
    parser.add_argument("--cells", type=int, default=default, help="about N hex surface cells")
    parser.add_argument("--timeout", type=float, default=default, metavar="S",
                        help="seconds for each mesh (all its steps); default none")
    parser.add_argument("--memory-limit", type=float, default=default, metavar="GB",
                        help="address space of each step, in GB; default none")
    parser.add_argument("--hex-format", choices=("mesh", "vtk"), default=default,
                        help="hex.mesh (MEDIT, default) or hex.vtk")
    parser.add_argument("--creases", type=float, default=default, metavar="DEG",
                        help="quads: edges onto the sharp edges inside faces (45 for CAD parts; "
                        "default 0, off)")


class _LineParser(argparse.ArgumentParser):
    def error(self, message):
        raise ValueError(message)


def _line_parser():
    p = _LineParser(prog="manifest line", add_help=False)
    add_mesh_options(p, default=argparse.SUPPRESS)
    p.add_argument("--name", default=argparse.SUPPRESS)
    return p


def _with(options, given):
    given = {k: v for k, v in given.items() if k != "name"}
    if "faces" in given or "size" in given:   # a line's cell size replaces the run's
        options = dataclasses.replace(options, faces=None, size=None)
    return dataclasses.replace(options, **given)


def read_manifest(path, options):
    """[(path, options, name or None)] of a manifest: one mesh a line, relative to the
    manifest's folder, then that mesh's options; '#' starts a comment."""
    out = []
    base = Path(path).parent
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        try:
            words = shlex.split(line, comments=True)
            if not words:
                continue
            given = vars(_line_parser().parse_args(words[1:]))
            out.append((str((base / words[0]).resolve()), _with(options, given), given.get("name")))
        except ValueError as exc:
            raise ValueError("%s:%d: %s" % (path, number, exc)) from None
    return out


def is_mesh(path):
    return Path(path).suffix.lower() in MESH_SUFFIXES


def collect(inputs, options, out=None):
    """The Jobs of INPUTS in order: a mesh file (by its suffix), every mesh in a folder (all
    depths, sorted; none from the output folder out) or a manifest (any other file). Names are
    the files' stems made safe, with -2, -3, ... on repeats."""
    found = []
    skip = Path(out).resolve() if out else None
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            found += [(str(f.resolve()), options, None) for f in sorted(p.rglob("*"))
                      if f.is_file() and is_mesh(f) and not (skip and f.resolve().is_relative_to(skip))]
        elif is_mesh(p):
            found.append((str(p.resolve()), options, None))   # a missing one fails as that mesh
        elif p.is_file():
            found += read_manifest(p, options)
        else:
            raise FileNotFoundError("%s: no such mesh, folder or manifest" % item)
    if not found:
        raise ValueError("no meshes (%s) in %s" % (", ".join(MESH_SUFFIXES), " ".join(map(str, inputs))))
    jobs, taken = [], set()
    for path, opts, name in found:
        base = re.sub(r"[^A-Za-z0-9_-]", "_", name or Path(path).stem) or "mesh"
        name, k = base, 1
        while name in taken:
            k += 1
            name = "%s-%d" % (base, k)
        taken.add(name)
        jobs.append(Job(name, path, opts))
    return jobs
