// Seeded generator of random polycubes with known truth, shared by the C++, Python and Blender
// tests and the benchmarks: a union of boxes (minus tunnels) in general position so that every
// corner has exactly three edges, genus 0..3, faces with holes; triangulated, then deformed.
#pragma once

#include "polycube/types.h"

#include <Eigen/Geometry>
#include <cstdint>

namespace polycube {

struct RandomPolycubeOptions {
  std::uint64_t seed = 1;
  int genus = 0;                 // 0..3 tunnels through the base block
  int boxes = 3;                 // random boxes unioned onto the base (Random layout)
  bool face_with_hole = true;    // guarantee at least one face with an inner loop
  // PillarGrid: a base plate with pillars x pillars standing on it (many patches, one face
  // with pillars^2 holes); for benchmarks with 10..10,000 patches. Ignores boxes/genus.
  int pillars = 0;
  // Comb: a bar 1 x 0.3 x 0.2 with `teeth` teeth in a row on top, across its depth (4 patches
  // a tooth), each tooth's width, height and the gap after it `tooth` * [1, 2]: features down
  // to 1e-6 of the bar. The bar grows longer than 1 where the teeth need it. Ignores
  // boxes/genus/pillars.
  int teeth = 0;
  double tooth = 0.01;
  int target_triangles = 4000;   // approximate triangle count of the triangulation
  // Deformation after triangulation (all zero: the exact polycube surface).
  double smooth = 0.0;           // Laplacian smoothing strength, 0..1 (few iterations)
  double bend = 0.0;             // bending angle in radians over the bounding box
  double noise = 0.0;            // normal noise amplitude relative to the mesh edge length
  bool random_pose = true;       // random rotation, uniform scale in [0.2, 5] and translation
};

struct RandomPolycube {
  RowMatrixX3d V;           // #V by 3 deformed, posed mesh
  RowMatrixX3i F;           // #F by 3, counter-clockwise seen from outside
  RowMatrixX2i seams;       // #S by 2 vertex pairs: every mesh edge on a polycube edge
  RowMatrixX3d corners;     // #N by 3 polycube corners, posed but not deformed
  std::vector<int> corner_vertices;  // #N mesh vertex at each corner
  // Truth of the generated polycube.
  int nodes = 0, arcs = 0, patches = 0, genus = 0, inner_loops = 0;
  // The pose applied: world = scale * rotation * p + translation.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double scale = 1.0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

RandomPolycube random_polycube(const RandomPolycubeOptions& options);

}  // namespace polycube
