"""Real CAD test meshes for the quad and hex meshers.

Models mechanical parts the way a designer would in OpenCASCADE (boxes, cylinders,
a torus, boolean unions and cuts, fillets, chamfers) through gmsh's Python API, meshes
each one at a fixed element size (a fraction of its bounding-box diagonal) and writes
it as a closed, 2-manifold, outward-oriented triangle OBJ. The tests and the bench call
it; every part declares its genus and is checked before it is written.

    python tests/cad/make_parts.py OUTDIR [--only NAME ...] [--all] [--size S] [--list]

or, imported:  from make_parts import PARTS, build;  V, F = build("pipe", "pipe.obj")

Default set: every part but the extra ones (plate_holes_100k), which --all or --only
adds. --size overrides the default fraction 0.015 for the parts that do not fix their
own (the 100K part does). Needs only gmsh and numpy; output is byte-for-byte repeatable.
"""

import argparse
import math
import os
import sys
import tempfile
from collections import OrderedDict, namedtuple

import gmsh
import numpy as np

occ = gmsh.model.occ
DEFAULT_SIZE = 0.015

# size: own element size (None: --size or DEFAULT_SIZE); corner: (point, number of planar
# faces that must meet at the OCC vertex there); extra: not in the default set.
Part = namedtuple("Part", "description builder genus size corner extra")
PARTS = OrderedDict()


def part(genus, description, corner=None):
    def register(fn):
        PARTS[fn.__name__] = Part(description, fn, genus, None, corner, False)
        return fn
    return register


# --- modelling helpers (all return OCC dimTags lists) ---------------------------------

def box(x0, y0, z0, x1, y1, z1):
    return [(3, occ.addBox(x0, y0, z0, x1 - x0, y1 - y0, z1 - z0))]


def cyl(x, y, z, dx, dy, dz, r):
    return [(3, occ.addCylinder(x, y, z, dx, dy, dz, r))]


def union(*solids):
    first, *rest = solids
    return occ.fuse(first, [dt for s in rest for dt in s])[0]


def cut(solid, *tools):
    return occ.cut(solid, [dt for t in tools for dt in t])[0]


def curves_in(x0, y0, z0, x1, y1, z1, eps=1e-3):
    occ.synchronize()
    return [t for _, t in gmsh.model.getEntitiesInBoundingBox(
        x0 - eps, y0 - eps, z0 - eps, x1 + eps, y1 + eps, z1 + eps, 1)]


def halfspace(n, extent=1000.0):
    """The solid {x : n.x <= 0} (clipped to a big cube): a big box below z = 0 turned onto n."""
    hs = box(-extent, -extent, -2 * extent, extent, extent, 0)
    n = np.asarray(n, float) / np.linalg.norm(n)
    axis = np.cross([0, 0, 1], n)
    if np.linalg.norm(axis) > 1e-12:
        occ.rotate(hs, 0, 0, 0, *axis, math.acos(np.clip(n[2], -1, 1)))
    elif n[2] < 0:
        occ.rotate(hs, 0, 0, 0, 1, 0, 0, math.pi)
    return hs


def bend(cx, cy, cz, radius, r, start_angle):
    """A quarter torus around the z axis through (cx, cy, cz), from start_angle on."""
    t = [(3, occ.addTorus(cx, cy, cz, radius, r, angle=math.pi / 2))]
    occ.rotate(t, cx, cy, cz, 0, 0, 1, start_angle)
    return t


# --- parts ------------------------------------------------------------------------------

@part(0, "block with one full-length step (MAMBO-like simple block)")
def block():
    return cut(box(0, 0, 0, 60, 40, 30), box(-1, -1, 15, 61, 20, 31))


@part(0, "box with three steps down its top (four treads)")
def step_block():
    return cut(box(0, 0, 0, 100, 40, 50),
               *(box(25 * k, -1, 50 - 10 * k, 101, 41, 51) for k in (1, 2, 3)))


@part(0, "box with a closed rectangular slot milled into its top")
def slot_block():
    return cut(box(0, 0, 0, 80, 50, 30), box(15, 19, 18, 65, 31, 31))


@part(1, "box with one round through-hole")
def through_hole():
    return cut(box(0, 0, 0, 60, 60, 30), cyl(30, 30, -1, 0, 0, 32, 12))


@part(1, "cube with a channel bent 90 deg: enters the top, leaves the side")
def twisted_hole():
    # A torus whose axis is the cube's top edge x = z = 60 (major radius 30): only a quarter
    # of its tube lies in the cube, from the top face to the x = 60 face, crossing both square.
    channel = [(3, occ.addTorus(60, 30, 60, 30, 8, zAxis=[0, 1, 0]))]
    return cut(box(0, 0, 0, 60, 60, 60), channel)


def _l_bracket():
    return union(box(0, 0, 0, 80, 40, 10), box(0, 0, 0, 10, 40, 60))


@part(0, "L-shaped bracket")
def l_bracket():
    return _l_bracket()


@part(2, "L-shaped bracket, one mounting hole in each leg")
def l_bracket_holes():
    return cut(_l_bracket(), cyl(55, 20, -1, 0, 0, 12, 6), cyl(-1, 20, 40, 12, 0, 0, 6))


@part(0, "inverted-T bracket: a web standing on a base plate")
def t_bracket():
    return union(box(0, 0, 0, 90, 40, 10), box(40, 0, 0, 50, 40, 60))


@part(0, "two cubes overlapping 3 mm along one vertical edge")
def two_blocks_edge():
    # A 3 x 3 mm prism of overlap keeps the union a manifold solid (edge contact would not).
    return union(box(0, 0, 0, 40, 40, 40), box(37, 37, 0, 77, 77, 40))


def faceted_corner(k, t=0.35, size=(60, 50, 40)):
    """A block whose corner at the origin has k planar faces: the 3 box faces plus k - 3
    chamfer-like cuts by planes through the corner. The faces at the corner form a spherical
    polygon (its link), first the octant X, Y, Z; each cut takes off one polygon vertex d by
    the plane through 0 and the points a fraction t from d along its two polygon edges,
    so it adds exactly one side (one face)."""
    link = [np.eye(3)[i] for i in range(3)]
    normals = []
    for step in range(k - 3):
        i = [2, 0, 1][step] if step < 3 else 2 * (step - 3) + 1  # Z, X, Y, then new ones
        d, a, b = link[i], link[i - 1], link[(i + 1) % len(link)]
        p, q = d + t * (a - d), d + t * (b - d)
        n = np.cross(p, q)
        n = n if n @ d > 0 else -n  # {n.x <= 0} keeps a and b, loses d
        normals.append(n)
        link[i:i + 1] = [p, q]
    solid = box(0, 0, 0, *size)
    return cut(solid, *(halfspace(-n) for n in normals)) if normals else solid


@part(0, "block, 5 planar faces at one corner (2 cuts through it)", corner=((0, 0, 0), 5))
def corner5():
    return faceted_corner(5)


@part(0, "block, 7 planar faces at one corner (4 cuts through it)", corner=((0, 0, 0), 7))
def corner7():
    return faceted_corner(7)


@part(0, "block, 8 planar faces at one corner (5 cuts through it)", corner=((0, 0, 0), 8))
def corner8():
    return faceted_corner(8)


def holed_plate(centres, r=7):
    return cut(box(0, 0, 0, 120, 80, 10), *(cyl(x, y, -1, 0, 0, 12, r) for x, y in centres))


FOUR = [(20, 20), (100, 20), (20, 60), (100, 60)]


@part(3, "plate with 3 round holes in a row")
def plate_holes3():
    return holed_plate([(25, 40), (60, 40), (95, 40)])


@part(4, "plate with 4 round holes near its corners")
def plate_holes():
    return holed_plate(FOUR)


@part(5, "plate with 5 round holes (corners and centre)")
def plate_holes5():
    return holed_plate(FOUR + [(60, 40)])


@part(0, "block, filleted vertical edges, chamfered top rim")
def fillet_chamfer():
    b = box(0, 0, 0, 80, 60, 40)
    vol = occ.fillet([b[0][1]], curves_in(0, 0, 0, 0, 0, 40) + curves_in(80, 0, 0, 80, 0, 40)
                     + curves_in(0, 60, 0, 0, 60, 40) + curves_in(80, 60, 0, 80, 60, 40), [8])
    top_rim = curves_in(0, 0, 40, 80, 60, 40)
    occ.synchronize()
    top = [t for _, t in gmsh.model.getEntitiesInBoundingBox(-1, -1, 39.9, 81, 61, 40.1, 2)]
    return occ.chamfer([vol[0][1]], top_rim, top * len(top_rim), [3])


@part(1, "thin pipe: two straight legs and a 90 deg bend")
def pipe():
    def rod(r, ext):  # leg along x, bend of radius 20, leg along y
        return union(cyl(-ext, 0, 0, 40 + ext, 0, 0, r), bend(40, 20, 0, 20, r, -math.pi / 2),
                     cyl(60, 20, 0, 0, 40 + ext, 0, r))
    return cut(rod(6, 0), rod(4.5, 1))


# Its own size, which --size leaves alone: 0.0051 of the diagonal gives 102,146 triangles.
PARTS["plate_holes_100k"] = PARTS["plate_holes"]._replace(
    description="plate_holes meshed to about 100,000 triangles", size=0.0051, extra=True)


# --- meshing, export, checks ------------------------------------------------------------

def corner_faces(point):
    """Distinct planes of the OCC faces at the model vertex at point."""
    e = 1e-6
    verts = gmsh.model.getEntitiesInBoundingBox(*(c - e for c in point), *(c + e for c in point), 0)
    if len(verts) != 1:
        return None
    faces = {f for c in gmsh.model.getAdjacencies(0, verts[0][1])[0]
             for f in gmsh.model.getAdjacencies(1, c)[0]}
    planes = set()
    for f in faces:
        if gmsh.model.getType(2, f) != "Plane":
            return None
        n = np.array(gmsh.model.getNormal(f, [0, 0]))
        planes.add(tuple(np.round(n / np.linalg.norm(n), 6)))
    return len(planes)


def mesh_part(name, size=None):
    """Model and mesh one part; returns V (n x 3 float), F (m x 3, 0-based)."""
    p = PARTS[name]
    frac = p.size or size or DEFAULT_SIZE
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        for opt, val in [("General.Terminal", 0), ("General.NumThreads", 1),
                         ("Mesh.Algorithm", 6), ("Mesh.RandomSeed", 1),
                         ("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
                         ("Mesh.MeshSizeExtendFromBoundary", 0), ("Geometry.OCCBoundsUseStl", 1)]:
            gmsh.option.setNumber(opt, val)
        gmsh.model.add(name)
        p.builder()
        occ.synchronize()
        vols = gmsh.model.getEntities(3)
        if len(vols) != 1:
            raise RuntimeError(f"{name}: {len(vols)} volumes, expected 1")
        if p.corner and corner_faces(p.corner[0]) != p.corner[1]:
            raise RuntimeError(f"{name}: {corner_faces(p.corner[0])} planes at the corner, "
                               f"expected {p.corner[1]}")
        lo, hi = np.split(np.array(gmsh.model.getBoundingBox(*vols[0])), 2)
        h = frac * float(np.linalg.norm(hi - lo))
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.model.mesh.generate(2)  # one model: surfaces share the nodes on their curves
        tris = []
        for _, s in gmsh.model.getBoundary(vols, combined=False):
            types, _, nodes = gmsh.model.mesh.getElements(2, abs(s))
            tris.append(np.asarray(nodes[list(types).index(2)], np.int64).reshape(-1, 3))
        tags, coords, _ = gmsh.model.mesh.getNodes()
    finally:
        gmsh.finalize()
    T = np.concatenate(orient_patches(tris))
    used, F = np.unique(T, return_inverse=True)  # drops nodes of no triangle
    order = np.argsort(tags)
    V = coords.reshape(-1, 3)[order[np.searchsorted(tags[order], used)]]
    F = F.reshape(-1, 3)
    V = np.round(V, 6) + 0.0  # what the OBJ holds; + 0.0 turns -0.0 into 0.0
    if signed_volume(V, F) < 0:
        F = F[:, ::-1]
    return V, np.ascontiguousarray(F)


def orient_patches(patches):
    """Flip whole faces' triangle sets so that neighbours agree across shared edges.
    gmsh orients each face consistently in itself, but not always as the face sits in the
    solid (a pocket's floor came out reversed); the volume's sign fixes the whole later."""
    T = np.concatenate(patches)
    pid = np.repeat(np.arange(len(patches)), [3 * len(t) for t in patches])
    src, dst = T.ravel(), np.roll(T, -1, axis=1).ravel()
    ukey = np.minimum(src, dst) * (T.max() + 1) + np.maximum(src, dst)
    order = np.argsort(ukey, kind="stable")
    pair = ukey[order][1:] == ukey[order][:-1]
    h1, h2 = order[:-1][pair], order[1:][pair]
    links = {}
    for a, b, same_way in zip(pid[h1], pid[h2], src[h1] == src[h2]):
        if a != b:
            links.setdefault(a, {})[b] = links.setdefault(b, {})[a] = bool(same_way)
    flip, todo = {0: False}, [0]
    while todo:  # breadth-first over faces; a clash is left to check() to report
        a = todo.pop()
        for b, same_way in links.get(a, {}).items():
            if b not in flip:
                flip[b] = flip[a] ^ same_way
                todo.append(b)
    return [t[:, ::-1] if flip.get(i) else t for i, t in enumerate(patches)]


def signed_volume(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->", a, np.cross(b, c))) / 6


def _components(n, a, b):
    """Connected-component labels of n nodes joined by edges a-b (hook and shortcut)."""
    lab = np.arange(n)
    while True:
        la, lb = lab[a], lab[b]
        m = np.minimum(la, lb)
        new = lab.copy()
        np.minimum.at(new, la, m)
        np.minimum.at(new, lb, m)
        while not np.array_equal(new[new], new):
            new = new[new]
        if np.array_equal(new, lab):
            return lab
        lab = new


def check(V, F, genus=None):
    """Problems of the triangle surface V, F (0-based) as strings; [] means closed,
    2-manifold, one component, consistently and outward oriented, of the given genus,
    without degenerate triangles, duplicate or unused vertices."""
    V, F = np.asarray(V, float), np.asarray(F, np.int64)
    nv, nf = len(V), len(F)
    if nf == 0 or F.min() < 0 or F.max() >= nv:
        return ["no triangles or indices out of range"]
    bad, nused = [], len(np.unique(F))
    if nused != nv:
        bad.append(f"{nv - nused} unreferenced vertices")
    if len(np.unique(V, axis=0)) != nv:
        bad.append(f"{nv - len(np.unique(V, axis=0))} duplicate vertices")
    area = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1) / 2
    if area.min() <= 0:
        bad.append(f"{int((area <= 0).sum())} zero-area triangles")
    # Half-edge h = 3 t + k runs F[t, k] -> F[t, k+1]; each needs exactly one reverse twin.
    src, dst = F.ravel(), np.roll(F, -1, axis=1).ravel()
    key, rkey = src * nv + dst, dst * nv + src
    order = np.argsort(key)
    pos = np.clip(np.searchsorted(key[order], rkey), 0, len(key) - 1)
    twin = order[pos]
    if len(np.unique(key)) != len(key) or not np.array_equal(key[twin], rkey):
        return bad + ["not a closed, consistently oriented edge-manifold surface"]
    comps = len(np.unique(_components(nf, np.arange(3 * nf) // 3, twin // 3)))
    if comps != 1:
        bad.append(f"{comps} components")
    # Around a vertex, corner h goes to the corner of the twin's triangle at the same
    # vertex; one fan per vertex, or the vertex is pinched (non-manifold).
    nxt = twin - twin % 3 + (twin + 1) % 3
    fans = len(np.unique(_components(3 * nf, np.arange(3 * nf), nxt)))
    if fans != nused:
        bad.append(f"{fans - nused} non-manifold (pinched) vertices")
    chi = nv - len(key) // 2 + nf
    if genus is not None and comps == 1 and chi != 2 - 2 * genus:
        bad.append(f"Euler characteristic {chi} (genus {(2 - chi) / 2:g}), expected genus {genus}")
    if signed_volume(V, F) <= 0:
        bad.append("volume not positive (normals point inward)")
    return bad


def write_obj(path, V, F, comment=""):
    with open(path, "w", newline="\n") as f:
        if comment:
            f.write(f"# {comment}\n")
        f.write("".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in V))
        f.write("".join(f"f {i} {j} {k}\n" for i, j, k in F + 1))


def build(name, path, size=None):
    """Mesh part name and write it to path; returns V, F (0-based). Raises ValueError if
    the mesh fails check()."""
    V, F = mesh_part(name, size)
    bad = check(V, F, PARTS[name].genus)
    if bad:
        raise ValueError(f"{name}: " + "; ".join(bad))
    write_obj(path, V, F, f"{name}: {PARTS[name].description} (tests/cad/make_parts.py)")
    return V, F


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir", nargs="?", help="where <name>.obj go (a temporary folder with --list)")
    ap.add_argument("--only", nargs="+", metavar="NAME", choices=list(PARTS))
    ap.add_argument("--all", action="store_true", help="also the extra parts (plate_holes_100k)")
    ap.add_argument("--size", type=float, help=f"element size / bbox diagonal ({DEFAULT_SIZE})")
    ap.add_argument("--list", action="store_true", help="print name, triangles, vertices, genus")
    args = ap.parse_args(argv)
    if not args.outdir and not args.list:
        ap.error("OUTDIR is required without --list")
    names = args.only or [n for n, p in PARTS.items() if args.all or not p.extra]
    with tempfile.TemporaryDirectory() as tmp:
        outdir = args.outdir or tmp
        os.makedirs(outdir, exist_ok=True)
        rows, failed = [], 0
        for name in names:
            try:
                V, F = build(name, os.path.join(outdir, name + ".obj"), args.size)
                rows.append((name, len(F), len(V), PARTS[name].genus, PARTS[name].description))
            except Exception as e:  # OCC failures come as plain Exception from gmsh
                failed += 1
                print(f"FAILED {e}", file=sys.stderr)
    if args.list:
        print(f"{'name':<18} {'triangles':>9} {'vertices':>8} {'genus':>5}  description")
        for r in rows:
            print(f"{r[0]:<18} {r[1]:>9} {r[2]:>8} {r[3]:>5}  {r[4]}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
