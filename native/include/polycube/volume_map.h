// VolumeMap: a tetrahedral mesh mapped onto the volume of the polycube (paper Sec. 6.3, step
// 4, a fixed-boundary volume parameterization). Surface vertices are pinned at their places on
// the polycube mesh, interior ones placed by a volumetric harmonic map (Wang et al. 2004), and
// every tetrahedron that map inverts is untangled with the boundary fixed (the foldover-free
// barrier of Garanzha et al. 2021 in 3D, the same code as the surface's).
#pragma once

#include "polycube/tet_mesh.h"

#include <map>
#include <string>

namespace polycube {

struct VolumeMapOptions {
  enum class Weights {
    Cotangent,  // default: the linear finite-element Laplacian of the input tetrahedra
    Uniform,    // graph Laplacian of the tetrahedra's edges
  };
  Weights weights = Weights::Cotangent;
  double degenerate_volume = 1e-6;  // a tetrahedron below this * the mean target volume counts as
                                    // inverted (keeps the pull-back's point location well posed)
  ParameterizationOptions::Untangle untangle;  // the barrier's settings, as for the surface
  // Then minimize the same energy over all interior vertices: the harmonic map shears the
  // tetrahedra near the boundary, and the hexes there inherit it.
  bool relax = true;
};

struct VolumeMap {
  RowMatrixX3d X;            // #V by 3 the tet mesh's vertices on the polycube (target frame)
  int initial_inverted = 0;  // inverted or degenerate tetrahedra of the harmonic map
  int inverted = 0;          // after untangling; 0 on success
  double volume = 0;         // sum of the signed volumes in X: the polycube's volume
  double min_volume = 0;     // the smallest signed volume over the mean
};

struct VolumeMapResult {
  VolumeMap map;
  // SelfIntersection (with the count) when tetrahedra stay inverted; InvalidArgument when
  // `boundary` does not match the mesh.
  Report report;
  std::map<std::string, double> time_ms;  // harmonic, untangle, relax
};

// tets      a TetMesh (positions give the Laplacian and the untangling's reference shapes)
// boundary  #tets.boundary by 3 target positions of the surface vertices, a closed surface
//           oriented like tets' (counter-clockwise from outside), in the target frame, which
//           must differ from tets.V's by a rotation, scale and translation at most
VolumeMapResult map_volume(const TetMesh& tets, const RowMatrixX3d& boundary,
                           const VolumeMapOptions& options = {});

}  // namespace polycube
