// Hex and quad mesh files that Gmsh, ParaView and HexaLab open: MEDIT .mesh (Vertices, then
// Hexahedra or Quadrilaterals) and legacy VTK unstructured grids (ASCII, cell type 12 or 9).
// Both keep VTK's vertex order (RowMatrixX8i's, RowMatrixX4i's): a hex mesh written and read
// back is the same mesh.
#pragma once

#include "polycube/hex_mesh.h"
#include "polycube/quad_mesh.h"

#include <string>

namespace polycube {

struct HexMeshFile {
  RowMatrixX3d V;  // #V by 3
  RowMatrixX8i H;  // #H by 8, 0-based, VTK order
};

// By extension: .mesh (MEDIT, 1-based ids, reference 0) or .vtk (with each hex's scaled
// Jacobian as the cell scalars `scaled_jacobian`). Full double precision.
// Throws std::runtime_error for another extension or when the file cannot be written.
void write_hex_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX8i& H);

// Q: #Q by 4, counter-clockwise seen from outside. By extension: .mesh or .vtk, whose cell
// scalars are quality's per-quad `scaled_jacobian` and `surface_jacobian` (the least corner by
// Verdict's measure and against the input; <= 0 is an inverted or folded quad). Throws
// std::runtime_error as write_hex_mesh does, and when quality's figures are not #Q long.
void write_quad_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX4i& Q,
                     const QuadQuality& quality);

// Reads what write_hex_mesh writes (and such files from other tools: MEDIT sections other than
// Vertices and Hexahedra are skipped; VTK cells must all be hexahedra). Throws
// std::runtime_error with the file name on malformed input.
HexMeshFile read_hex_mesh(const std::string& path);

}  // namespace polycube
