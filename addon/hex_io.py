# Hex mesh arrays for display: numpy only, no bpy. The faces, the figures (per-hex scaled
# Jacobian) and the .mesh / .vtk files come from the core (polycube.hex_faces, hex_mesh,
# write_hex_mesh).

import os

import numpy as np

from . import native

EXTENSIONS = (".mesh", ".vtk")


def hex_faces(H):
    """(Q #Q by 4, hexes #Q by 2) int64: every face of the hexes once and the hexes on either
    side (-1 on the boundary), as the core's hex_faces gives them."""
    Q, hexes = native.load().hex_faces(np.asarray(H, dtype=np.int64).reshape(-1, 8))
    return (np.asarray(Q, dtype=np.int64).reshape(-1, 4),
            np.asarray(hexes, dtype=np.int64).reshape(-1, 2))


def face_minimum(per_hex, hexes):
    """#Q: the minimum of per_hex over the (one or two) hexes of each face."""
    per_hex = np.asarray(per_hex, dtype=np.float64)
    a = per_hex[hexes[:, 0]]
    b = np.where(hexes[:, 1] >= 0, per_hex[np.maximum(hexes[:, 1], 0)], np.inf)
    return np.minimum(a, b)


def on_faces(Q, B, values):
    """#Q: values (per row of the quads B) on the faces Q with the same vertices, NaN on the
    others."""
    Q = np.sort(np.asarray(Q, dtype=np.int64).reshape(-1, 4), axis=1)
    B = np.sort(np.asarray(B, dtype=np.int64).reshape(-1, 4), axis=1)
    at = {tuple(b): v for b, v in zip(B.tolist(), np.asarray(values, dtype=np.float64).tolist())}
    return np.array([at.get(tuple(q), np.nan) for q in Q.tolist()], dtype=np.float64)


def path_problem(path):
    """None when `path` (absolute) can be written as a hex mesh, else why not."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in EXTENSIONS:
        return "'%s' is neither .mesh nor .vtk: hex meshes are written as MEDIT .mesh or " \
               "legacy VTK .vtk" % path
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        return "Folder '%s' does not exist: cannot write '%s'" % (folder, path)
    if os.path.isdir(path):
        return "'%s' is a folder, not a file" % path
    if not os.access(folder, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        return "'%s' is not writable" % path
    return None
