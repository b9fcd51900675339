# What the add-on knows about a source mesh: the per-object cache of native results (not saved)
# and what goes into the .blend on Object.polycube (settings, figures, the rebuild state).
#
# The Solution of the core is not saved: `state_json` keeps what is needed to rebuild it
# deterministically (frame, permutation, target offsets, the optimal offsets for a check). In
# memory it is Generate's, and the meshers mesh it (it keeps its mesh and constraints).
# Nothing here creates objects (writers.py) or reads the global bpy.context.

import hashlib
import json

import numpy as np

from . import mesh_io, native

NO_GRAPH = "No graph edges: mark the layout graph as seams first"

# Solutions of the core, keyed by the solve key stored on the source (rebuilt by re-solving
# with the stored inputs when first needed: after reopening the file or undo).
_CACHE = {}
_CACHE_SIZE = 16
_suspend_updates = 0


# ---------------------------------------------------------------------------------------------
# The source mesh

def source_of(obj):
    """The mesh an output object (polycube, polycube mesh, quads, hexes) came from, or the
    object itself."""
    if obj is not None and obj.type == 'MESH':
        src = obj.polycube.source_object
        if src is not None and src.type == 'MESH':
            return src
    return obj


def object_problem(obj):
    """A message when `obj` cannot be used as a source mesh, else None."""
    if obj is None:
        return "No active object: select a mesh object with a seam graph"
    if obj.type != 'MESH':
        return "'%s' is not a mesh (it is of type %s): select a mesh object" % (
            obj.name, obj.type)
    return None


def native_problem():
    if native.module() is None and native.load() is None:
        return native.error() or "native module 'polycube' is not loaded"
    return None


def read_source_checked(obj):
    """(data, warnings, error). Syncs Edit Mode, refuses empty meshes, warns on modifiers."""
    warnings = []
    data = mesh_io.read_source(obj)
    if len(data["V"]) == 0 or len(data["F"]) == 0:
        return None, warnings, "Mesh '%s' is empty: it has no vertices or faces" % obj.name
    if len(obj.modifiers):
        warnings.append("'%s' has %d modifier(s): using the base mesh, modifiers are ignored"
                        % (obj.name, len(obj.modifiers)))
    return data, warnings, None


def message_of(exc):
    return getattr(exc, "message", None) or str(exc)


def field(result, name, default=None):
    """A field of a core result, whether it comes back as an object or a dict."""
    if isinstance(result, dict):
        return result.get(name, default)
    return getattr(result, name, default)


# ---------------------------------------------------------------------------------------------
# Problems and statistics

def _error_elements(err, data):
    """Map an error dict of the core onto Blender element indices of the source mesh."""
    verts = sorted(set(int(v) for v in err.get("vertices", ()) if 0 <= int(v) < len(data["V"])))
    pairs = np.asarray(list(err.get("edges", ())), dtype=np.int64).reshape(-1, 2)
    eids = mesh_io.edge_ids_of_pairs(data["edges"], pairs)
    edges = sorted(set(int(e) for e in eids if e >= 0))
    tris = np.asarray(list(err.get("faces", ())), dtype=np.int64)
    tris = tris[(tris >= 0) & (tris < len(data["tri_polygon"]))]
    faces = sorted(set(int(f) for f in data["tri_polygon"][tris]))
    return {"vertices": verts, "edges": edges, "faces": faces,
            "patches": [int(p) for p in err.get("patches", ())],
            "arcs": [int(a) for a in err.get("arcs", ())]}


def store_problems(settings, errors, omitted, data):
    settings.problems.clear()
    for err in errors:
        item = settings.problems.add()
        item.code = str(err.get("code", ""))
        item.message = str(err.get("message", ""))
        item.elements = json.dumps(_error_elements(err, data) if data is not None else {})
    settings.problems_omitted = int(omitted)
    settings.active_problem = 0


def store_stats(settings, info):
    for key in ("nodes", "arcs", "patches", "genus", "inner_loops", "dimension"):
        setattr(settings, key, int(info.get(key, 0) if isinstance(info, dict)
                                   else getattr(info, key)))


def store_figures(group, res, keys):
    """Copy the figures `keys` of a core result into a settings group, typed as declared."""
    for key in keys:
        setattr(group, key, type(getattr(group, key))(field(res, key, 0)))


MESH_FIGURES = ("inverted", "degenerate", "split_vertices", "dirichlet_mean", "dirichlet_max",
                "area_ratio_mean", "area_ratio_max")
QUAD_FIGURES = ("faces", "vertices", "coarse_faces", "irregular", "min_scaled_jacobian",
                "turned_over", "folded", "crushed", "mean_scaled_jacobian", "hausdorff")
HEX_FIGURES = ("hexes", "vertices", "min_scaled_jacobian", "mean_scaled_jacobian", "inverted",
               "crushed", "boundary_folded", "hausdorff")


def store_mesher_figures(group, res, keys):
    """The figures of a quad_mesh / hex_mesh result, its cell and time: the output is fresh."""
    store_figures(group, res, keys)
    group.cell = float(res["size"])
    group.time_ms = float(res["time_ms"]["total"])
    group.stale = False


def mesher_succeeded(settings, res):
    """A mesher solved the graph: its statistics, and no problems left."""
    store_stats(settings, res["solution"])
    settings.validated, settings.graph_ok = True, True
    settings.problems.clear()


def mark_outputs_stale(settings):
    """The polycube changed: the meshes made from it are out of date."""
    for group in (settings.mesh, settings.quads, settings.hex):
        if group.object is not None:
            group.stale = True


# ---------------------------------------------------------------------------------------------
# Rebuild state and the cache of Solutions

def load_state(settings):
    if not settings.state_json:
        return None
    try:
        return json.loads(settings.state_json)
    except ValueError:
        return None


def _solve_key(state):
    inputs = {k: state[k] for k in sorted(state) if k != "offsets"}
    return hashlib.sha1(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def solve_kwargs(state, target_offsets=None, refit=False):
    """Keywords of polycube.solve for the inputs in `state`: energy, constraints, and the
    frame / permutation fixed unless refit. The Solution keeps the constraints for the
    meshers' integer polycube, so lengths stay whole cells."""
    kwargs = dict(energy=state["energy"], min_length=state["min_length"],
                  lengths=[(int(a), float(l)) for a, l in state["lengths"]],
                  separations=[(int(i), int(j), float(lo)) for i, j, lo in state["separations"]])
    if not refit and state.get("frame"):
        fr = state["frame"]
        kwargs.update(frame={"rotation": np.asarray(fr["rotation"], dtype=np.float64),
                             "scale": float(fr["scale"]),
                             "translation": np.asarray(fr["translation"], dtype=np.float64)},
                      permutation=[int(p) for p in state["permutation"]],
                      fit_rotation=False, try_permutations=False)
    if target_offsets is not None:
        kwargs["target_offsets"] = np.asarray(target_offsets, dtype=np.float64)
    return kwargs


def solve(data, state, target_offsets=None, refit=False):
    """Call polycube.solve with the inputs in `state` (frame/permutation fixed unless refit)."""
    return native.module().solve(data["V"], data["F"], data["seams"],
                                 **solve_kwargs(state, target_offsets, refit))


def entry_of(solution, min_length):
    polygon_patch = np.asarray(solution.polygon_patch, dtype=np.int64)
    patch_axis = np.asarray(solution.patch_axis, dtype=np.int64)
    return {"solution": solution, "polygon_patch": polygon_patch,
            "polygon_axis": patch_axis[polygon_patch] if len(polygon_patch) else polygon_patch,
            "patch_axis": patch_axis, "dimension": int(solution.dimension),
            "min_length": float(min_length)}


def _cache_put(key, entry):
    _CACHE.pop(key, None)
    _CACHE[key] = entry
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))


def clear_cache():
    _CACHE.clear()


def get_solution(src):
    """(entry, message): the Solution of the last Generate of `src`, rebuilt by re-solving with
    the stored frame, permutation and constraints when it is not in memory (after reopening
    the file or undo)."""
    settings = src.polycube
    state = load_state(settings)
    if state is None:
        return None, "No polycube yet: click Generate Polycube"
    key = _solve_key(state)
    entry = _CACHE.get(key)
    if entry is not None:
        return entry, ""
    problem = native_problem()
    if problem:
        return None, problem
    data = mesh_io.read_source(src)
    if len(data["V"]) == 0:
        return None, "Mesh '%s' is empty: click Generate Polycube" % src.name
    if mesh_io.fingerprint(data) != state["fingerprint"]:
        return None, ("Mesh '%s' changed since the last Generate: click Generate Polycube"
                      % src.name)
    pc = native.module()
    try:
        sol = solve(data, state, target_offsets=state.get("target_offsets"))
    except (pc.PolycubeError, ValueError) as exc:
        return None, "Could not rebuild the polycube: %s" % message_of(exc)
    entry = entry_of(sol, state["min_length"])
    stored = np.asarray(state.get("offsets", []), dtype=np.float64)
    offsets = np.asarray(sol.offsets, dtype=np.float64)
    entry["rebuild_deviation"] = (float(np.abs(stored - offsets).max())
                                  if stored.shape == offsets.shape and len(stored) else 0.0)
    _cache_put(key, entry)
    return entry, ""


def store_solution(src, entry, state, data):
    """Results, sliders (at 0) and rebuild state of a fresh solution on src.polycube; the
    caller writes the polycube object."""
    sol = entry["solution"]
    settings = src.polycube
    state["offsets"] = [float(x) for x in np.asarray(sol.offsets)]
    state["frame"] = {"rotation": np.asarray(sol.rotation, dtype=float).tolist(),
                      "scale": float(sol.scale),
                      "translation": np.asarray(sol.translation, dtype=float).tolist()}
    state["permutation"] = [int(p) for p in np.asarray(sol.permutation)]
    state["fingerprint"] = mesh_io.fingerprint(data)
    settings.state_json = json.dumps(state)
    settings.fingerprint = state["fingerprint"]
    _cache_put(_solve_key(state), entry)
    store_stats(settings, sol)
    settings.energy = float(sol.energy)
    settings.valid = bool(sol.valid)
    settings.graph_ok = True
    settings.validated = True
    settings.problems.clear()
    settings.problems_omitted = 0
    with suspended_updates():
        settings.coefficients.clear()
        for p in np.asarray(sol.free_patches, dtype=np.int64):
            item = settings.coefficients.add()
            item.patch = int(p)
            item.axis = int(entry["patch_axis"][p])
            item.value = 0.0
    settings.active_coefficient = 0
    mark_outputs_stale(settings)


# ---------------------------------------------------------------------------------------------
# Sliders and constraints

class suspended_updates:
    """Slider writes inside this block do not move the polycube object."""

    def __enter__(self):
        global _suspend_updates
        _suspend_updates += 1

    def __exit__(self, *exc):
        global _suspend_updates
        _suspend_updates -= 1
        return False


def updates_suspended():
    return _suspend_updates > 0


def coefficient_values(settings):
    c = np.zeros(len(settings.coefficients), dtype=np.float64)
    if len(c):
        settings.coefficients.foreach_get("value", c)
    return c


def reset_coefficients(settings):
    with suspended_updates():
        for item in settings.coefficients:
            item.value = 0.0


def constraint_inputs(settings):
    lengths, separations = [], []
    for c in settings.constraints:
        if c.kind in {'LENGTH', 'FLIP'}:
            lengths.append([int(c.arc), float(c.length)])
        else:
            separations.append([int(c.patch_a), int(c.patch_b), float(c.lower)])
    return lengths, separations


def mesher_inputs(src, data):
    """(inputs, message): what the meshers start from, for mesher_call(), so that they see the
    polycube the user sees: the Solution of the last Generate (which keeps its mesh, frame and
    constraints), moved to the slider values. Without a Generate, the panel's settings (fitted
    afresh). Inputs are None when the stored polycube cannot be used (message says why)."""
    settings = src.polycube
    state = load_state(settings)
    if state is None:
        if len(settings.constraints):
            return None, ("%d constraint(s) not applied yet: click Generate Polycube first"
                          % len(settings.constraints))
        state = {"energy": settings.solve.energy, "min_length": float(settings.solve.min_length),
                 "lengths": [], "separations": []}
        return solve_kwargs(state, refit=True), ""
    if mesh_io.fingerprint(data) != state.get("fingerprint"):
        return None, ("Mesh '%s' changed since the last Generate: click Generate Polycube "
                      "first" % src.name)
    if not settings.slider_valid:
        return None, ("The polycube is not valid (the sliders left the valid region): click "
                      "Make Valid or Reset first")
    entry, msg = get_solution(src)
    if entry is None:
        return None, msg
    sol, c = entry["solution"], coefficient_values(settings)
    return {"solution": sol.at(c) if len(c) and np.any(c) else sol}, ""


def mesher_call(mesher, data, inputs, **options):
    """polycube's `mesher` ("quad_mesh" or "hex_mesh") on mesher_inputs()'s inputs (plus
    mesher keywords): the Solution's own method, or without one the module's, solving `data`."""
    kwargs = dict(inputs)
    sol = kwargs.pop("solution", None)
    if sol is not None:
        return getattr(sol, mesher)(**kwargs, **options)
    return getattr(native.module(), mesher)(data["V"], data["F"], data["seams"], **kwargs, **options)
