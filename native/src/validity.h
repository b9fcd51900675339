// The validity checks behind check_validity() (polycube.h, defined here), with the extra detail
// the Embedding stage's degeneracy loop needs: the Polycube stage's second job. Internal to
// Polycube and Embedding; it reads LayoutGraph, ShapeSpace and Validity, so it stands beside the
// stage, not in detail/.
#pragma once

#include "polycube/polycube.h"

namespace polycube::detail {

// Two arcs of one face that cross or touch (the Fig. 19 degeneracy).
struct ArcContact {
  int patch = -1;
  int a = -1, b = -1;
};

struct ValidityDetail {
  Validity validity;
  std::vector<ArcContact> arc_contacts;
  std::vector<int> unnested_faces;  // faces without contacts whose loops do not nest
};

ValidityDetail check_validity_detail(const LayoutGraph& graph, const ShapeSpace& space,
                                     const Eigen::VectorXd& offsets,
                                     const ValidityOptions& options);

}  // namespace polycube::detail
