// The statistics every front end reports (CLI JSON, Python to_dict, the Blender panel).
#pragma once

#include "polycube/solve.h"

#include <nlohmann/json.hpp>

namespace polycube {

using Json = nlohmann::ordered_json;

Json errors_json(const Report& report);  // [{code, message, vertices, edges, faces, patches, arcs}]
Json graph_stats(const LayoutGraph& graph);  // nodes, arcs, patches, genus, inner_loops, euler_check, reoriented
// graph_stats plus dimension, energy, valid, rotation, scale, translation, permutation, ...
Json solution_stats(const Solution& solution);

}  // namespace polycube
