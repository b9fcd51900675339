// The statistics every front end reports (CLI JSON, Python to_dict and the result dicts' figures,
// the Blender panel): one serialization per result, so that they name the same keys.
#pragma once

#include "polycube/hex_mesh.h"
#include "polycube/solve.h"

#include <nlohmann/json.hpp>

namespace polycube {

using Json = nlohmann::ordered_json;

Json errors_json(const Report& report);  // [{code, message, vertices, edges, faces, patches, arcs}]
Json graph_stats(const LayoutGraph& graph);  // nodes, arcs, patches, genus, inner_loops, euler_check, reoriented
// graph_stats plus dimension, energy, valid, rotation, scale, translation, permutation, ...
Json solution_stats(const Solution& solution);
// vertices, triangles, split_vertices, inverted, degenerate, initial_folds (their sum),
// untangled_patches, dirichlet_mean/max, area_ratio_mean/max, time_ms
Json parameterization_stats(const ParameterizationResult& result);
// faces, vertices, coarse_faces, irregular, corners, min/mean_scaled_jacobian, inverted, crushed,
// turned_over, folded, min_surface_jacobian, hausdorff, euler, size, moved, onto_solution, time_ms
Json quad_mesh_stats(const QuadMeshResult& result);
// hexes, vertices, cells, padding, min/mean_scaled_jacobian, inverted, crushed, histogram,
// boundary_quads, boundary_euler, boundary_folded, hausdorff, size, initial_inverted, onto_solution,
// time_ms
Json hex_mesh_stats(const HexMeshResult& result);

}  // namespace polycube
