# Hex mesh arrays for display: numpy only, no bpy. The figures (per-hex scaled Jacobian) and
# the .mesh / .vtk files come from the core (polycube.hex_mesh, polycube.write_hex_mesh).

import os

import numpy as np

# Faces of a VTK hexahedron, counter-clockwise seen from outside (the core's kFaces).
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4],
                      [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]], dtype=np.int64)
EXTENSIONS = (".mesh", ".vtk")


def hex_faces(H):
    """(Q #Q by 4, hexes #Q by 2): every face of the hexes once (a face shared by two hexes is
    merged, kept as the first hex sees it: outward from it), and the hexes using it (-1 in the
    second column for a boundary face). Ordered by first appearance."""
    H = np.asarray(H, dtype=np.int64).reshape(-1, 8)
    all_faces = H[:, HEX_FACES].reshape(-1, 4)
    owner = np.repeat(np.arange(len(H), dtype=np.int64), 6)
    if len(all_faces) == 0:
        return np.zeros((0, 4), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    key = np.sort(all_faces, axis=1)
    _, first, inverse, counts = np.unique(key, axis=0, return_index=True,
                                          return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    if counts.max() > 2:
        raise ValueError("a face is shared by %d hexes" % int(counts.max()))
    order = np.argsort(first, kind="stable")        # unique id -> output row
    row = np.empty(len(order), dtype=np.int64)
    row[order] = np.arange(len(order))
    hexes = np.full((len(order), 2), -1, dtype=np.int64)
    face_row = row[inverse]
    is_first = np.zeros(len(all_faces), dtype=bool)
    is_first[first] = True
    hexes[face_row[is_first], 0] = owner[is_first]
    hexes[face_row[~is_first], 1] = owner[~is_first]
    return all_faces[first[order]], hexes


def face_minimum(per_hex, hexes):
    """#Q: the minimum of per_hex over the (one or two) hexes of each face."""
    per_hex = np.asarray(per_hex, dtype=np.float64)
    a = per_hex[hexes[:, 0]]
    b = np.where(hexes[:, 1] >= 0, per_hex[np.maximum(hexes[:, 1], 0)], np.inf)
    return np.minimum(a, b)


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
