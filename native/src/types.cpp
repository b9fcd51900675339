#include "polycube/types.h"

namespace polycube {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::EmptyMesh: return "empty_mesh";
    case ErrorCode::IndexOutOfRange: return "index_out_of_range";
    case ErrorCode::NonFiniteCoordinate: return "non_finite_coordinate";
    case ErrorCode::CoordinateRange: return "coordinate_range";
    case ErrorCode::DegenerateTriangle: return "degenerate_triangle";
    case ErrorCode::OpenMesh: return "open_mesh";
    case ErrorCode::NonManifoldEdge: return "non_manifold_edge";
    case ErrorCode::NonManifoldVertex: return "non_manifold_vertex";
    case ErrorCode::InconsistentOrientation: return "inconsistent_orientation";
    case ErrorCode::MultipleComponents: return "multiple_components";
    case ErrorCode::SeamNotMeshEdge: return "seam_not_mesh_edge";
    case ErrorCode::BadSeamValence: return "bad_seam_valence";
    case ErrorCode::SeamLoopWithoutNode: return "seam_loop_without_node";
    case ErrorCode::SelfLoopArc: return "self_loop_arc";
    case ErrorCode::SameSideArc: return "same_side_arc";
    case ErrorCode::OddPatchValence: return "odd_patch_valence";
    case ErrorCode::TooFewPatches: return "too_few_patches";
    case ErrorCode::PatchWithHandle: return "patch_with_handle";
    case ErrorCode::ColoringConflict: return "coloring_conflict";
    case ErrorCode::ForcedZeroArc: return "forced_zero_arc";
    case ErrorCode::InfeasibleConstraints: return "infeasible_constraints";
    case ErrorCode::ZeroLengthArc: return "zero_length_arc";
    case ErrorCode::SelfIntersection: return "self_intersection";
    case ErrorCode::InvalidArgument: return "invalid_argument";
  }
  return "unknown";
}

void Report::add(Error e) {
  if (int(errors.size()) < max_errors)
    errors.push_back(std::move(e));
  else
    ++omitted;
}

void Report::merge(const Report& other) {
  for (const Error& e : other.errors) add(e);
  omitted += other.omitted;
}

}  // namespace polycube
