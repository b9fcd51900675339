// Hex mesh files that Gmsh, ParaView and HexaLab open: MEDIT .mesh (Vertices, Hexahedra) and
// legacy VTK unstructured grids (ASCII, cell type 12). Both keep VTK's hexahedron vertex order
// (RowMatrixX8i's): a mesh written and read back is the same mesh.
#pragma once

#include "polycube/hex_mesh.h"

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

// Reads what write_hex_mesh writes (and such files from other tools: MEDIT sections other than
// Vertices and Hexahedra are skipped; VTK cells must all be hexahedra). Throws
// std::runtime_error with the file name on malformed input.
HexMeshFile read_hex_mesh(const std::string& path);

}  // namespace polycube
