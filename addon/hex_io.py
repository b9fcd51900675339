# Hex mesh arrays for display and export: numpy only, no bpy.
#
# The binding's hex_mesh() returns V (#V by 3) and H (#H by 8, VTK order) and the figures, but
# neither the per-hex scaled Jacobian nor the core's .mesh / .vtk writer (polycube/hex_io.h).
# Until it does, the two functions below mirror the core exactly (same formula, same files);
# the callers prefer the binding's own `scaled_jacobian` key and `write_hex_mesh` when present.

import os

import numpy as np

# Faces of a VTK hexahedron, counter-clockwise seen from outside (the core's kFaces).
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4],
                      [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]], dtype=np.int64)
# The three edge neighbours of each corner, in the order that is positive for a cube.
_NEIGHBOURS = np.array([[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7],
                        [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]], dtype=np.int64)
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


def scaled_jacobians(V, H):
    """#H scaled Jacobians (Verdict's, as polycube::hex_scaled_jacobian): the minimum over
    the 8 corners of the triple product of the corner's edges over their lengths; 0 for a
    zero-length edge."""
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    H = np.asarray(H, dtype=np.int64).reshape(-1, 8)
    corner = V[H]                                            # #H, 8, 3
    e = V[H[:, _NEIGHBOURS]] - corner[:, :, None, :]         # #H, 8, 3 edges, 3
    length = np.linalg.norm(e, axis=3).prod(axis=2)          # #H, 8
    triple = np.einsum("hkj,hkj->hk", e[:, :, 0], np.cross(e[:, :, 1], e[:, :, 2]))
    tiny = length <= np.finfo(np.float64).tiny
    sj = np.minimum(np.where(tiny, 0.0, triple / np.where(tiny, 1.0, length)).min(axis=1), 1.0)
    sj[tiny.any(axis=1)] = 0.0
    return sj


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


def write_hex_mesh(path, V, H):
    """The core's write_hex_mesh: MEDIT (1-based ids, reference 0) or legacy ASCII VTK (cell
    type 12) by extension, full double precision. Raises OSError / ValueError."""
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    H = np.asarray(H, dtype=np.int64).reshape(-1, 8)
    ext = os.path.splitext(path)[1].lower()
    if ext not in EXTENSIONS:
        raise ValueError("%s: hex meshes are written as .mesh or .vtk" % path)
    with open(path, "w") as out:
        if ext == ".mesh":
            out.write("MeshVersionFormatted 2\nDimension 3\nVertices\n%d\n" % len(V))
            np.savetxt(out, np.column_stack([V, np.zeros(len(V))]), fmt="%.17g %.17g %.17g %d")
            out.write("Hexahedra\n%d\n" % len(H))
            np.savetxt(out, np.column_stack([H + 1, np.zeros(len(H), dtype=np.int64)]),
                       fmt="%d")
            out.write("End\n")
        else:
            out.write("# vtk DataFile Version 3.0\npolycube hex mesh\nASCII\n"
                      "DATASET UNSTRUCTURED_GRID\nPOINTS %d double\n" % len(V))
            np.savetxt(out, V, fmt="%.17g")
            out.write("CELLS %d %d\n" % (len(H), 9 * len(H)))
            np.savetxt(out, np.column_stack([np.full(len(H), 8, dtype=np.int64), H]), fmt="%d")
            out.write("CELL_TYPES %d\n" % len(H))
            np.savetxt(out, np.full((len(H), 1), 12, dtype=np.int64), fmt="%d")
