# Settings and results stored on Object.polycube (saved in the .blend).
#
# The Solution of the core is not stored: `state_json` keeps what is needed to rebuild it
# deterministically (frame, permutation, target offsets, the optimal offsets for a check).

import math

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)


def _coefficient_changed(self, context):
    # self.id_data is the source object owning this coefficient; no global context is read.
    from . import writers
    writers.on_coefficient_changed(self.id_data)


class PolycubeCoefficient(bpy.types.PropertyGroup):
    value: FloatProperty(
        name="Value", description="Coefficient of this basis vector (0 = optimal fit); moves "
        "the patch along its normal axis, in units of the bounding-box diagonal",
        default=0.0, soft_min=-0.5, soft_max=0.5, step=0.1, precision=4,
        update=_coefficient_changed)
    patch: IntProperty(name="Patch", description="Patch this basis vector moves", default=-1)
    axis: IntProperty(name="Axis", description="Normal axis of the patch (0 X, 1 Y, 2 Z)",
                      default=0)


CONSTRAINT_KINDS = [
    ("LENGTH", "Length", "Prescribed signed arc length (k times its length when added)"),
    ("FLIP", "Flip", "Arc direction reversed (negated signed length)"),
    ("SEPARATION", "Keep apart", "Two parallel patches stay on their current sides"),
]


class PolycubeConstraint(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=CONSTRAINT_KINDS, default="LENGTH")
    arc: IntProperty(name="Arc", default=-1)
    factor: FloatProperty(name="Factor", default=1.0)
    length: FloatProperty(name="Length", description="Target signed length (local units)",
                          default=0.0, precision=5)
    patch_a: IntProperty(name="Patch A", default=-1)
    patch_b: IntProperty(name="Patch B", default=-1)
    lower: FloatProperty(name="Lower", description="offset(A) - offset(B) >= lower",
                         default=0.01, precision=5)


class PolycubeProblem(bpy.types.PropertyGroup):
    code: StringProperty(name="Code")
    message: StringProperty(name="Message")
    # JSON lists of Blender element indices of the source mesh (vertices, edges, polygons).
    elements: StringProperty(name="Elements", default="{}")


ENERGIES = [
    ("planes", "Planes", "Fit each patch's plane to its triangles"),
    ("nodes", "Nodes", "Fit the polycube's corners to the node vertices"),
]


# The meshers' sizing: by cell size, or by a count of their own.
_BY_CELL_SIZE = ("SIZE", "Cell size", "Edge length of the integer polycube's unit cells")
QUAD_SIZINGS = [_BY_CELL_SIZE, ("FACES", "Face count", "About this many quads after subdivision")]
HEX_SIZINGS = [_BY_CELL_SIZE, ("CELLS", "Cell count", "About this many unit cells on the surface")]

QUAD_SCHEMES = [
    ("bilinear", "Bilinear", "Subdivided points stay on their cells' faces"),
    ("catmark", "Catmull-Clark", "Smooth subdivision; the polycube's edges stay sharp creases"),
]


class PolycubeSolveSettings(bpy.types.PropertyGroup):
    """Options of Generate (Object.polycube.solve)."""
    energy: EnumProperty(name="Energy", items=ENERGIES, default="planes")
    min_length: FloatProperty(name="Min length", description="Minimum arc length (local units,"
                              " fraction of the bounding-box diagonal)", default=0.01,
                              min=1e-6, soft_max=0.2, precision=4)


class PolycubeProposalSettings(bpy.types.PropertyGroup):
    """Options of Propose Seams and Fill Small Handles (Object.polycube.proposal)."""
    detail: FloatProperty(name="Detail", description="More detail: more, smaller charts (0.5 "
                          "suits CAD-like and organic models)", default=0.5, min=0.0, max=1.0,
                          precision=2)
    attempts: IntProperty(name="Attempts", description="Settings tried (other details, turned "
                          "frames) until the layout embeds as a valid polycube with a bijective "
                          "map; each costs about as much as the first. Past the 9th only when "
                          "none went through and one was valid", default=21, min=1, max=30)
    replace: BoolProperty(name="Replace Seams", description="Discard the seams already "
                          "marked; off: they are kept and the proposal builds around them",
                          default=False)
    fill_max_area: FloatProperty(name="Max Area", description="Fill Small Handles fills the "
                                 "handles within balls below this fraction of the surface area "
                                 "(Propose Seams sets it to what fills the handles it names)",
                                 default=0.002, min=1e-5, max=1.0, precision=4, step=0.01)


def _stale(output, stage):
    """The flag of an output made before the polycube last changed (its panel asks for `stage`
    again)."""
    return BoolProperty(name="%s out of date" % output, description="The polycube changed "
                        "since the last %s" % stage, default=False)


class _MesherFigures:
    """The figures Quad Mesh and Hex Mesh both report."""
    min_scaled_jacobian: FloatProperty(name="Min scaled Jacobian", default=0.0)
    mean_scaled_jacobian: FloatProperty(name="Mean scaled Jacobian", default=0.0)
    cell: FloatProperty(name="Cell", description="Cell size used (local units)", default=0.0,
                        precision=5)
    time_ms: FloatProperty(name="Time (ms)", default=0.0)


class PolycubeMeshSettings(bpy.types.PropertyGroup):
    """The polycube mesh of Parameterize (Object.polycube.mesh): quality of the last map; both
    counts must be 0."""
    object: PointerProperty(name="Polycube mesh", type=bpy.types.Object)
    inverted: IntProperty(name="Inverted", description="Triangles of the polycube mesh "
                          "flipped on their face (0 for a bijective map)", default=0)
    degenerate: IntProperty(name="Degenerate", description="Triangles of (almost) zero area on "
                            "their face (0 for a bijective map)", default=0)
    split_vertices: IntProperty(name="Split vertices", description="Vertices added by "
                                "splitting chords (then the copy is triangulated)", default=0)
    dirichlet_mean: FloatProperty(name="Dirichlet mean", description="Area-weighted mean "
                                  "symmetric Dirichlet energy (4 = isometric)", default=0.0)
    dirichlet_max: FloatProperty(name="Dirichlet max", default=0.0)
    area_ratio_mean: FloatProperty(name="Area ratio mean", description="Area-weighted mean of "
                                   "max(a'/a, a/a') (1 = area kept)", default=0.0)
    area_ratio_max: FloatProperty(name="Area ratio max", default=0.0)
    stale: _stale("Polycube mesh", "Parameterize")


class PolycubeQuadSettings(_MesherFigures, bpy.types.PropertyGroup):
    """Options and figures of Quad Mesh (Object.polycube.quads)."""
    sizing: EnumProperty(name="Sizing", items=QUAD_SIZINGS, default="SIZE")
    cell_size: FloatProperty(name="Cell size", description="Unit cell of the integer polycube, "
                             "as a fraction of the bounding-box diagonal; no larger than the "
                             "shortest polycube edge", default=0.03, min=1e-4, soft_max=0.5,
                             precision=4)
    target_faces: IntProperty(name="Faces", description="Target number of quads after "
                              "subdivision", default=4000, min=6, soft_max=200000)
    level: IntProperty(name="Subdivisions", description="Uniform OpenSubdiv levels: 4^level "
                       "quads per cell", default=1, min=0, max=8, soft_max=4)
    scheme: EnumProperty(name="Scheme", items=QUAD_SCHEMES, default="bilinear")
    untangle: BoolProperty(name="Untangle", description="Where the surface map folds quads, "
                           "slide their vertices on the surface to raise the worst quad; off: the "
                           "vertices as pulled back", default=True)
    crease_angle: FloatProperty(name="Creases", description="With Untangle: quad edges move onto "
                                "the source's sharp edges inside a polycube face (normals more "
                                "than this apart) that no seam follows; 45 degrees suits CAD "
                                "parts, 0 is off (on organic meshes it folds more quads)",
                                subtype='ANGLE', default=0.0, min=0.0, max=math.radians(179))

    object: PointerProperty(name="Quad mesh", type=bpy.types.Object)
    faces: IntProperty(name="Faces", default=0)
    vertices: IntProperty(name="Vertices", default=0)
    coarse_faces: IntProperty(name="Coarse faces", description="Unit cells (quads before "
                              "subdivision)", default=0)
    irregular: IntProperty(name="Irregular vertices", description="Vertices of valence other "
                           "than 4 (the polycube's corners)", default=0)
    turned_over: IntProperty(name="Turned over", description="Quads facing away from the "
                             "source's surface (flipped whole: the scaled Jacobian misses "
                             "them)", default=0)
    folded: IntProperty(name="Folded", description="Quads with a corner folded against the "
                        "source: its Jacobian against the normal of the source triangle "
                        "under it <= 0 (bent over a sharp edge: the scaled Jacobian misses "
                        "them)", default=0)
    crushed: IntProperty(name="Crushed", description="Quads whose shortest edge is under 1 % "
                         "of the median quad's (collapsed: the scaled Jacobian misses them)",
                         default=0)
    hausdorff: FloatProperty(name="Hausdorff", description="Two-sided Hausdorff distance to "
                             "the source, relative to its bounding-box diagonal", default=0.0,
                             precision=5)
    stale: _stale("Quad mesh", "Quad Mesh")


class PolycubeHexSettings(_MesherFigures, bpy.types.PropertyGroup):
    """Options and figures of Hex Mesh (Object.polycube.hex)."""
    sizing: EnumProperty(name="Sizing", items=HEX_SIZINGS, default="SIZE")
    cell_size: FloatProperty(name="Cell size", description="Unit cell of the integer polycube "
                             "(the hexes' edge length), as a fraction of the bounding-box "
                             "diagonal", default=0.05, min=1e-3, soft_max=0.5, precision=4)
    target_cells: IntProperty(name="Surface cells", description="About this many unit cells "
                              "on the surface", default=1500, min=6, soft_max=50000)
    padding: BoolProperty(name="Padding", description="One layer of hexes along the surface, "
                          "so that no hex has two faces on it", default=True)
    filepath: StringProperty(name="File", description="Write the hex mesh here (.mesh MEDIT "
                             "or .vtk legacy VTK, by extension); empty: no file", default="",
                             subtype='FILE_PATH')

    object: PointerProperty(name="Hex mesh", type=bpy.types.Object,
                            description="The faces of the last Hex Mesh")
    hexes: IntProperty(name="Hexes", default=0)
    vertices: IntProperty(name="Vertices", default=0)
    inverted: IntProperty(name="Inverted", description="Hexes with a scaled Jacobian <= 0",
                          default=0)
    crushed: IntProperty(name="Crushed", description="Hexes whose shortest edge is under 1 % "
                         "of the median hex's (crushed flat: the scaled Jacobian misses them)",
                         default=0)
    boundary_folded: IntProperty(name="Folded boundary quads", description="Boundary quads "
                                 "with a corner folded against the source (as the quad mesh's "
                                 "Folded)", default=0)
    hausdorff: FloatProperty(name="Hausdorff", description="Two-sided Hausdorff distance of "
                             "the boundary quads to the source, relative to its bounding-box "
                             "diagonal", default=0.0, precision=5)
    written: StringProperty(name="Written", description="File written by the last Hex Mesh "
                            "(empty: none)", default="")
    stale: _stale("Hex mesh", "Hex Mesh")


PLACEMENTS = [
    ("BESIDE", "Beside the Source", "Each output in its own place along x, beside the source "
     "(polycube, polycube mesh, quads, hexes in that order)"),
    ("IN_PLACE", "On the Source", "Each output on the source, which is hidden (Alt+H shows it) "
     "with the other outputs"),
]


class PolycubeSettings(bpy.types.PropertyGroup):
    placement: EnumProperty(name="Place Outputs", items=PLACEMENTS, default="BESIDE",
                            description="Where the outputs go in the collection \"Polycube\": "
                            "beside the source or on it with the source hidden (the source "
                            "itself is never moved)")
    # Graph statistics (from Validate or Generate).
    nodes: IntProperty(name="Nodes", default=0)
    arcs: IntProperty(name="Arcs", default=0)
    patches: IntProperty(name="Patches", default=0)
    genus: IntProperty(name="Genus", default=0)
    inner_loops: IntProperty(name="Inner loops", default=0)
    dimension: IntProperty(name="Dimension", description="Dimension of the shape space",
                           default=0)
    energy: FloatProperty(name="Energy", default=0.0)
    valid: BoolProperty(name="Valid", description="The current polycube is valid", default=False)

    validated: BoolProperty(name="Validated", default=False)
    graph_ok: BoolProperty(name="Graph OK", default=False)
    status: StringProperty(name="Status", description="Last message of an operator")
    problems: CollectionProperty(type=PolycubeProblem)
    problems_omitted: IntProperty(default=0)
    active_problem: IntProperty(default=0)

    # Options per stage, with the figures of the stage's last run.
    solve: PointerProperty(type=PolycubeSolveSettings)
    proposal: PointerProperty(type=PolycubeProposalSettings)
    mesh: PointerProperty(type=PolycubeMeshSettings)
    quads: PointerProperty(type=PolycubeQuadSettings)
    hex: PointerProperty(type=PolycubeHexSettings)

    # The polycube and its shape space.
    polycube_object: PointerProperty(name="Polycube", type=bpy.types.Object)
    source_object: PointerProperty(name="Source", type=bpy.types.Object,
                                   description="Set on an object made from a mesh: that mesh")
    coefficients: CollectionProperty(type=PolycubeCoefficient)
    active_coefficient: IntProperty(default=0)
    constraints: CollectionProperty(type=PolycubeConstraint)
    active_constraint: IntProperty(default=0)

    # Live slider state.
    slider_valid: BoolProperty(name="Sliders valid", default=True)
    slider_message: StringProperty(name="Slider message")

    # Rebuild data (JSON, doubles kept exactly) and the mesh fingerprint at the last Generate.
    state_json: StringProperty(name="State", default="")
    fingerprint: StringProperty(name="Fingerprint", default="")


_classes = (PolycubeCoefficient, PolycubeConstraint, PolycubeProblem, PolycubeSolveSettings,
            PolycubeProposalSettings, PolycubeMeshSettings, PolycubeQuadSettings,
            PolycubeHexSettings, PolycubeSettings)


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.Object.polycube = PointerProperty(type=PolycubeSettings)


def unregister():
    del bpy.types.Object.polycube
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
