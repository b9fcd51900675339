#include "polycube/hex_io.h"

#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <vector>

namespace polycube {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

void write_medit(std::ostream& out, const RowMatrixX3d& V, const RowMatrixX8i& H) {
  out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << V.rows() << "\n";
  for (int v = 0; v < V.rows(); ++v) out << V(v, 0) << " " << V(v, 1) << " " << V(v, 2) << " 0\n";
  out << "Hexahedra\n" << H.rows() << "\n";
  for (int h = 0; h < H.rows(); ++h) {
    for (int k = 0; k < 8; ++k) out << H(h, k) + 1 << " ";
    out << "0\n";
  }
  out << "End\n";
}

void write_vtk(std::ostream& out, const RowMatrixX3d& V, const RowMatrixX8i& H) {
  out << "# vtk DataFile Version 3.0\npolycube hex mesh\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << V.rows() << " double\n";
  for (int v = 0; v < V.rows(); ++v) out << V(v, 0) << " " << V(v, 1) << " " << V(v, 2) << "\n";
  out << "CELLS " << H.rows() << " " << 9 * H.rows() << "\n";
  for (int h = 0; h < H.rows(); ++h) {
    out << 8;
    for (int k = 0; k < 8; ++k) out << " " << H(h, k);
    out << "\n";
  }
  out << "CELL_TYPES " << H.rows() << "\n";
  for (int h = 0; h < H.rows(); ++h) out << "12\n";
  // Each hex's scaled Jacobian, for a viewer to colour by (ParaView's Color By).
  out << "CELL_DATA " << H.rows() << "\nSCALARS scaled_jacobian double 1\nLOOKUP_TABLE default\n";
  for (int h = 0; h < H.rows(); ++h) out << hex_scaled_jacobian(V, H.row(h)) << "\n";
}

// Vertices: x y z ref; Hexahedra: 8 ids ref. Keywords are whole tokens.
HexMeshFile read_medit(std::istream& in, const std::string& path) {
  HexMeshFile m;
  std::string word;
  while (in >> word) {
    if (word == "Vertices") {
      long n;
      if (!(in >> n) || n < 0) bad(path, "bad vertex count");
      m.V.resize(n, 3);
      for (long v = 0; v < n; ++v) {
        int ref;
        if (!(in >> m.V(v, 0) >> m.V(v, 1) >> m.V(v, 2) >> ref)) bad(path, "truncated vertices");
      }
    } else if (word == "Hexahedra") {
      long n;
      if (!(in >> n) || n < 0) bad(path, "bad hexahedron count");
      m.H.resize(n, 8);
      for (long h = 0; h < n; ++h) {
        int ref;
        for (int k = 0; k < 8; ++k)
          if (!(in >> m.H(h, k))) bad(path, "truncated hexahedra");
        if (!(in >> ref)) bad(path, "truncated hexahedra");
      }
      m.H.array() -= 1;
    } else if (word == "End") {
      break;
    }
  }
  return m;
}

HexMeshFile read_vtk(std::istream& in, const std::string& path) {
  HexMeshFile m;
  std::string word;
  std::vector<int> types;
  while (in >> word) {
    if (word == "POINTS") {
      long n;
      std::string type;
      if (!(in >> n >> type) || n < 0) bad(path, "bad POINTS header");
      m.V.resize(n, 3);
      for (long v = 0; v < n; ++v)
        if (!(in >> m.V(v, 0) >> m.V(v, 1) >> m.V(v, 2))) bad(path, "truncated POINTS");
    } else if (word == "CELLS") {
      long n, size;
      if (!(in >> n >> size) || n < 0 || size != 9 * n) bad(path, "CELLS must all have 8 vertices");
      m.H.resize(n, 8);
      for (long h = 0; h < n; ++h) {
        int count;
        if (!(in >> count) || count != 8) bad(path, "a cell without 8 vertices");
        for (int k = 0; k < 8; ++k)
          if (!(in >> m.H(h, k))) bad(path, "truncated CELLS");
      }
    } else if (word == "CELL_TYPES") {
      long n;
      if (!(in >> n) || n != m.H.rows()) bad(path, "CELL_TYPES does not match CELLS");
      for (long h = 0; h < n; ++h) {
        int type;
        if (!(in >> type) || type != 12) bad(path, "a cell that is no hexahedron (type 12)");
      }
    }
  }
  return m;
}

}  // namespace

void write_hex_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX8i& H) {
  const bool medit = ends_with(path, ".mesh");
  if (!medit && !ends_with(path, ".vtk")) bad(path, "hex meshes are written as .mesh or .vtk");
  std::ofstream out(path);
  if (!out) bad(path, "cannot open for writing");
  out << std::setprecision(17);
  if (medit) write_medit(out, V, H);
  else write_vtk(out, V, H);
  if (!out.flush()) bad(path, "write failed");
}

HexMeshFile read_hex_mesh(const std::string& path) {
  const bool medit = ends_with(path, ".mesh");
  if (!medit && !ends_with(path, ".vtk")) bad(path, "hex meshes are read from .mesh or .vtk");
  std::ifstream in(path);
  if (!in) bad(path, "cannot open");
  HexMeshFile m = medit ? read_medit(in, path) : read_vtk(in, path);
  if (m.H.size() && (m.H.minCoeff() < 0 || m.H.maxCoeff() >= m.V.rows())) bad(path, "a hexahedron refers to a missing vertex");
  return m;
}

}  // namespace polycube
