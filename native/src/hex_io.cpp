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

// A named per-cell figure for a VTK viewer to colour by (ParaView's Color By).
struct CellScalars {
  const char* name;
  Eigen::VectorXd values;  // #cells
};

// Cells: #C by K vertex ids; section names the MEDIT keyword (Hexahedra, Quadrilaterals).
template <class Cells>
void write_medit(std::ostream& out, const RowMatrixX3d& V, const Cells& C, const char* section) {
  out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << V.rows() << "\n";
  for (int v = 0; v < V.rows(); ++v) out << V(v, 0) << " " << V(v, 1) << " " << V(v, 2) << " 0\n";
  out << section << "\n" << C.rows() << "\n";
  for (int c = 0; c < C.rows(); ++c) {
    for (int k = 0; k < C.cols(); ++k) out << C(c, k) + 1 << " ";
    out << "0\n";
  }
  out << "End\n";
}

// type is VTK's cell type (12 hexahedron, 9 quad).
template <class Cells>
void write_vtk(std::ostream& out, const RowMatrixX3d& V, const Cells& C, int type, const char* title,
               const std::vector<CellScalars>& scalars) {
  out << "# vtk DataFile Version 3.0\npolycube " << title << "\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << V.rows() << " double\n";
  for (int v = 0; v < V.rows(); ++v) out << V(v, 0) << " " << V(v, 1) << " " << V(v, 2) << "\n";
  out << "CELLS " << C.rows() << " " << (C.cols() + 1) * C.rows() << "\n";
  for (int c = 0; c < C.rows(); ++c) {
    out << C.cols();
    for (int k = 0; k < C.cols(); ++k) out << " " << C(c, k);
    out << "\n";
  }
  out << "CELL_TYPES " << C.rows() << "\n";
  for (int c = 0; c < C.rows(); ++c) out << type << "\n";
  if (!scalars.empty()) out << "CELL_DATA " << C.rows() << "\n";
  for (const CellScalars& s : scalars) {
    out << "SCALARS " << s.name << " double 1\nLOOKUP_TABLE default\n";
    for (int c = 0; c < C.rows(); ++c) out << s.values[c] << "\n";
  }
}

// Writes through write(out, medit) to path, ".mesh" (medit) or ".vtk" by extension.
template <class Write>
void write_file(const std::string& path, const char* what, Write write) {
  const bool medit = ends_with(path, ".mesh");
  if (!medit && !ends_with(path, ".vtk")) bad(path, std::string(what) + " are written as .mesh or .vtk");
  std::ofstream out(path);
  if (!out) bad(path, "cannot open for writing");
  out << std::setprecision(17);
  write(out, medit);
  if (!out.flush()) bad(path, "write failed");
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
  write_file(path, "hex meshes", [&](std::ostream& out, bool medit) {
    if (medit) return write_medit(out, V, H, "Hexahedra");
    Eigen::VectorXd sj(H.rows());
    for (int h = 0; h < H.rows(); ++h) sj[h] = hex_scaled_jacobian(V, H.row(h));
    write_vtk(out, V, H, 12, "hex mesh", {{"scaled_jacobian", sj}});
  });
}

void write_quad_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX4i& Q,
                     const QuadQuality& quality) {
  if (quality.scaled_jacobian.size() != Q.rows() || quality.surface_jacobian.size() != Q.rows())
    bad(path, "the quality figures are not those of these quads");
  write_file(path, "quad meshes", [&](std::ostream& out, bool medit) {
    if (medit) return write_medit(out, V, Q, "Quadrilaterals");
    write_vtk(out, V, Q, 9, "quad mesh",
              {{"scaled_jacobian", quality.scaled_jacobian}, {"surface_jacobian", quality.surface_jacobian}});
  });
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
