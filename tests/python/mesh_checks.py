"""Independent checks of written quad and hex meshes: they read the files with meshio and
recompute every figure from the vertices, without the product's own code or figures.

- Hexes (VTK / MEDIT corner order): the scaled Jacobian at each of the 8 corners (Verdict's
  triple product of the corner's three edges over their lengths); a hex is inverted when one
  corner is <= 0. The boundary (faces in one hex only) must be a closed, oriented 2-manifold.
- Quads: at each corner, the cross product of the edges into and out of it over their lengths,
  dotted with the unit normal of the input triangle under that corner (the nearest triangle to
  a point just inside the quad, so that a corner on a sharp edge takes the triangle on the
  quad's side; of equally near ones the better). A quad is folded when one corner is <= 0.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

# Verdict's corner neighbours of a hex in VTK order: positive triple product on the unit cube.
HEX_NEIGHBOURS = np.array([[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7],
                           [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]])
# Hex faces counter-clockwise seen from outside.
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4],
                      [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])


def read_cells(path: str, kind: str):
    """Points and the cells of one kind ("hexahedron", "quad", "triangle") of a mesh file."""
    import meshio
    m = meshio.read(path)
    cells = [c.data for c in m.cells if c.type == kind]
    if not cells:
        raise ValueError(f"{path}: no {kind} cells")
    return np.asarray(m.points, float)[:, :3], np.concatenate(cells).astype(np.int64)


def hex_corner_jacobians(V: np.ndarray, H: np.ndarray) -> np.ndarray:
    """#H by 8 scaled Jacobians (0 at a corner with a zero-length edge)."""
    x = V[H]                                  # H, 8, 3
    e = x[:, HEX_NEIGHBOURS] - x[:, :, None]  # H, 8, 3 edges, 3
    det = np.einsum("hki,hki->hk", e[:, :, 0], np.cross(e[:, :, 1], e[:, :, 2]))
    length = np.prod(np.linalg.norm(e, axis=3), axis=2)
    out = np.zeros_like(det)
    ok = length > 0
    out[ok] = det[ok] / length[ok]
    return out


def shortest_edges(V: np.ndarray, H: np.ndarray) -> np.ndarray:
    """#H: each hex's shortest edge (the scaled Jacobian does not see lengths: a hex crushed flat
    keeps its right angles)."""
    x = V[H]
    e = x[:, HEX_NEIGHBOURS] - x[:, :, None]  # every edge twice
    return np.linalg.norm(e, axis=3).min(axis=(1, 2))


def crushed(shortest: np.ndarray) -> int:
    """Cells whose shortest edge (one per cell) is under 1 % of the median cell's."""
    return int((shortest < 0.01 * np.median(shortest)).sum())


def _edge_counts(P: np.ndarray):
    """Directed edges of polygons P (#P by k) and how often each undirected edge occurs."""
    k = P.shape[1]
    a, b = P.reshape(-1), np.roll(P, -1, axis=1).reshape(-1)
    undirected = np.sort(np.stack([a, b], 1), axis=1)
    _, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    directed = np.unique(np.stack([a, b], 1), axis=0)
    return counts, len(directed) == len(a)


def closed_oriented(P: np.ndarray) -> bool:
    """Every edge in exactly two polygons, traversed once each way."""
    counts, distinct_directed = _edge_counts(P)
    return bool(np.all(counts == 2) and distinct_directed)


def hex_boundary(H: np.ndarray) -> np.ndarray:
    """Faces in one hex only, counter-clockwise seen from outside (#B by 4)."""
    faces = H[:, HEX_FACES].reshape(-1, 4)
    key = np.sort(faces, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return faces[counts[inverse.reshape(-1)] == 1]


def check_hexes(path: str, V_in: np.ndarray | None = None, F_in: np.ndarray | None = None) -> dict:
    """Per-corner scaled Jacobians and a closed boundary; with the input surface also the
    boundary quads as check_quads judges them (boundary_folded, boundary_min_sj)."""
    V, H = read_cells(path, "hexahedron")
    sj = hex_corner_jacobians(V, H).min(axis=1)
    B = hex_boundary(H)
    out = {"hexes": len(H), "inverted": int((sj <= 0).sum()), "min_sj": float(sj.min()),
           "mean_sj": float(sj.mean()), "boundary_quads": len(B), "closed": closed_oriented(B)}
    if V_in is not None:
        q = quad_corner_jacobians(V, B, Surface(V_in, F_in)).min(axis=1)
        out.update(boundary_folded=int((q <= 0).sum()), boundary_min_sj=float(q.min()))
    return out


class Surface:
    """A triangle mesh's exact nearest-triangle queries. Candidates come from sample points on
    every triangle, no two of a triangle's points farther than `spacing` from one of its samples:
    the nearest triangle, at distance d, has a sample within d + spacing, so once every sample
    within (best candidate's distance) + spacing is among the candidates, the answer is exact.
    Triangle centroids alone miss long thin triangles (couplingdown's: 162 folded quads against
    21 from its 24 nearest centroids)."""

    def __init__(self, V: np.ndarray, F: np.ndarray):
        self.V, self.F = V, F
        n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        self.normals = np.divide(n, length, out=np.zeros_like(n), where=length > 0)  # 0: no normal
        self.diagonal = float(np.linalg.norm(V.max(0) - V.min(0)))
        tri = V[F]
        longest = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
        self.spacing = float(np.median(longest))
        steps_of = np.maximum(1, np.ceil(longest / self.spacing).astype(int))
        points, owner = [], []
        for steps in np.unique(steps_of):
            group = np.where(steps_of == steps)[0]
            i, j = np.meshgrid(np.arange(steps + 1), np.arange(steps + 1), indexing="ij")
            keep = i + j <= steps                       # barycentric grid, step longest / steps
            b = np.stack([i[keep], j[keep]], axis=1) / steps
            w = np.column_stack([1 - b.sum(axis=1), b])  # samples, 3
            points.append(np.einsum("sk,tki->tsi", w, tri[group]).reshape(-1, 3))
            owner.append(np.repeat(group, len(w)))
        self.samples, self.owner = np.concatenate(points), np.concatenate(owner)
        self.tree = cKDTree(self.samples)

    def nearest(self, p: np.ndarray, k: int = 32):
        """The triangles nearest to each point of p (#p by 3): #p by k candidate ids and their
        distances, inf past the candidates; every triangle as near as the nearest is among them."""
        k = min(k, len(self.samples))
        _, near = self.tree.query(p, k=k)
        cand = self.owner[near]                           # p, k triangle ids
        d = _point_triangle_distance(p[:, None, :], self.V[self.F[cand]])
        reach = d.min(axis=1) + self.spacing
        inside = self.tree.query_ball_point(p, reach, return_length=True)
        more = np.where(inside > k)[0]                    # more samples in reach: all of them,
        wanted = 2 ** np.ceil(np.log2(inside[more])).astype(int)   # as the nearest 2^i samples
        for kk in np.unique(wanted):
            rows = more[wanted == kk]
            for chunk in np.array_split(rows, -(-len(rows) * kk // 2**20)):
                _, nb = self.tree.query(p[chunk], k=min(kk, len(self.samples)))
                tris = np.sort(self.owner[nb], axis=1)
                di = _point_triangle_distance(p[chunk][:, None, :], self.V[self.F[tris]])
                di[:, 1:][tris[:, 1:] == tris[:, :-1]] = np.inf   # a triangle once
                order = np.argsort(di, axis=1)[:, :k]
                cand[chunk] = np.take_along_axis(tris, order, axis=1)
                d[chunk] = np.take_along_axis(di, order, axis=1)
        return cand, d


def _point_triangle_distance(p, tri):
    """Distance of points p (..., 3) to triangles tri (..., 3, 3), by projection and edges."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    h = np.einsum("...i,...i->...", p - a, n)
    q = p - h[..., None] * n
    inside = np.ones(h.shape, bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("...i,...i->...", np.cross(v - u, q - u), n) >= 0
    best = np.where(inside, np.abs(h), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        e = v - u
        t = np.clip(np.einsum("...i,...i->...", p - u, e) / np.einsum("...i,...i->...", e, e), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - (u + t[..., None] * e), axis=-1))
    return best


def quad_corner_jacobians(V: np.ndarray, Q: np.ndarray, surface: Surface) -> np.ndarray:
    """#Q by 4 corner Jacobians signed by the input triangle under each corner. Where two
    triangles are equally near (the point just inside the corner lies over an input edge or
    vertex they share), the one that judges the corner better: a quad flat on a face whose
    chord along a hole's rim leaves it by a hair is not folded against the hole's wall."""
    x = V[Q]                                                  # Q, 4, 3
    e_in = x - np.roll(x, 1, axis=1)
    e_out = np.roll(x, -1, axis=1) - x
    cross = np.cross(e_in, e_out).reshape(-1, 3)
    length = (np.linalg.norm(e_in, axis=2) * np.linalg.norm(e_out, axis=2)).ravel()
    centre = x.mean(axis=1, keepdims=True)
    probe = (x + 1e-3 * (centre - x)).reshape(-1, 3)
    cand, d = surface.nearest(probe)
    tied = d <= d.min(axis=1, keepdims=True) + 1e-12 * surface.diagonal
    j = np.einsum("pi,pki->pk", cross, surface.normals[cand])
    out = np.full(length.shape, -1.0)
    ok = length > 0
    out[ok] = np.where(tied, j, -np.inf).max(axis=1)[ok] / length[ok]
    return out.reshape(x.shape[:2])


def check_quads(path: str, V_in: np.ndarray, F_in: np.ndarray) -> dict:
    V, Q = read_cells(path, "quad")
    sj = quad_corner_jacobians(V, Q, Surface(V_in, F_in)).min(axis=1)
    return {"quads": len(Q), "folded": int((sj <= 0).sum()), "min_sj": float(sj.min()),
            "mean_sj": float(sj.mean()), "closed": closed_oriented(Q)}
