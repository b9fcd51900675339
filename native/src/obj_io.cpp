#include "polycube/obj_io.h"

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale.h>
#include <sstream>
#include <stdexcept>

#include <sys/stat.h>
#include <unistd.h>

namespace polycube {

namespace {

[[noreturn]] void fail(const std::string& path, long line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

// A line of the file for a message: bytes beyond ASCII as \xNN (the file may be no UTF-8, and
// the message goes to a terminal, a JSON file, Python), at most 80 of them.
std::string shown(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size() && i < 80; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      out += char(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return text.size() > 80 ? out + "..." : out;
}

// The text of an input file, its lines whatever their ends (\n, \r\n, or \r alone: old Mac
// files, which getline would read as one line). A directory reads as empty on Linux, so it is
// refused here; a UTF-8 byte order mark (editors on Windows write one) is skipped; a control
// character other than tab or form feed (a NUL, say) means binary data, refused with its line.
class TextLines {
 public:
  explicit TextLines(const std::string& path) : path_(path) {
    if (std::filesystem::is_directory(path)) throw std::runtime_error(path + ": is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::ostringstream all;
    all << in.rdbuf();
    text_ = all.str();
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
  }
  size_t bytes() const { return text_.size(); }
  long line() const { return line_; }  // of the last line read, 1-based

  // The next line, without its end; false at the end of the file.
  bool next(std::string& line) {
    if (pos_ >= text_.size()) return false;
    ++line_;
    size_t end = pos_;
    for (; end < text_.size() && text_[end] != '\n' && text_[end] != '\r'; ++end) {
      const unsigned char c = static_cast<unsigned char>(text_[end]);
      if ((c < 0x20 && c != '\t' && c != '\f') || c == 0x7f) {
        char what[96];
        std::snprintf(what, sizeof what, "binary data (byte 0x%02x at column %zu): not a text mesh file", c,
                      end - pos_ + 1);
        fail(path_, line_, what);
      }
    }
    line.assign(text_, pos_, end - pos_);
    pos_ = end + (end < text_.size());
    if (end < text_.size() && text_[end] == '\r' && pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
    return true;
  }

 private:
  std::string path_, text_;
  size_t pos_ = 0;
  long line_ = 0;
};

// A 0-based vertex index from its text; an index beyond int's range is refused, not wrapped
// (4294967297 would read as 1).
int checked_index(long long i) {
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max())
    throw std::out_of_range("vertex index");
  return int(i);
}

// OBJ indices are 1-based, negative ones count back from the last vertex; "v/vt/vn" allowed.
int parse_index(const std::string& token, long num_vertices) {
  const std::string number = token.substr(0, token.find('/'));
  size_t used = 0;
  const long long i = std::stoll(number, &used);
  if (used != number.size()) throw std::invalid_argument("vertex index");
  return checked_index(i < 0 ? num_vertices + i : i - 1);
}

// strtod's reading in the C locale, whatever the process's: nan and inf are read, and so is
// a number beyond double's range (as +-inf). False unless the whole token is a number.
bool parse_coordinate(const std::string& token, double& x) {
  static const locale_t c_locale = newlocale(LC_ALL_MASK, "C", locale_t(0));
  char* end = nullptr;
  x = strtod_l(token.c_str(), &end, c_locale);
  return !token.empty() && end == token.c_str() + token.size();
}

// The coordinates of vertex v (0-based) on line ln; false unless there are three numbers. A
// non-finite one is kept and reported, not thrown: the file is readable, the mesh invalid.
bool read_point(std::istream& s, const std::string& path, long ln, int v, std::array<double, 3>& p,
                Report& report) {
  std::array<std::string, 3> text;
  for (int c = 0; c < 3; ++c)
    if (!(s >> text[c]) || !parse_coordinate(text[c], p[c])) return false;
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(p[c])) {
      report.add({ErrorCode::NonFiniteCoordinate,
                  path + ":" + std::to_string(ln) + ": vertex " + std::to_string(v) +
                      " (0-based) has a non-finite coordinate '" + text[c] + "'",
                  {v}, {}, {}, {}, {}});
      break;
    }
  return true;
}

template <class Rows>
auto to_matrix(const std::vector<Rows>& rows) {
  using Scalar = typename Rows::value_type;
  constexpr int Cols = int(std::tuple_size<Rows>::value);
  Eigen::Matrix<Scalar, Eigen::Dynamic, Cols, Eigen::RowMajor> M(rows.size(), Cols);
  for (size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < Cols; ++c) M(r, c) = rows[r][c];
  return M;
}

}  // namespace

ObjMesh read_obj(const std::string& path) {
  TextLines in(path);
  std::vector<std::array<double, 3>> verts;
  std::vector<std::array<int, 3>> tris;
  std::vector<std::array<int, 2>> lines;
  Report report;
  std::string text, tag;
  while (in.next(text)) {
    const long ln = in.line();
    std::istringstream s(text);
    if (!(s >> tag) || tag[0] == '#') continue;
    try {
      if (tag == "v") {
        std::array<double, 3> p;
        if (!read_point(s, path, ln, int(verts.size()), p, report))
          fail(path, ln, "a vertex needs three coordinates");
        verts.push_back(p);
      } else if (tag == "f" || tag == "l") {
        std::vector<int> ids;
        for (std::string tok; s >> tok;) ids.push_back(parse_index(tok, long(verts.size())));
        if (tag == "f") {
          if (ids.size() < 3) fail(path, in.line(), "a face needs at least three vertices");
          for (size_t k = 1; k + 1 < ids.size(); ++k) tris.push_back({ids[0], ids[k], ids[k + 1]});
        } else {
          if (ids.size() < 2) fail(path, in.line(), "a line needs at least two vertices");
          for (size_t k = 0; k + 1 < ids.size(); ++k) lines.push_back({ids[k], ids[k + 1]});
        }
      }
    } catch (const std::invalid_argument&) {
      fail(path, in.line(), "cannot parse '" + shown(text) + "'");
    } catch (const std::out_of_range&) {
      fail(path, in.line(), "number out of range in '" + shown(text) + "'");
    }
  }
  return {to_matrix(verts), to_matrix(tris), to_matrix(lines), std::move(report)};
}

namespace {

// The next line with content, '#' comments removed; false at the end of the file.
bool content_line(TextLines& in, std::istringstream& out) {
  for (std::string text; in.next(text);) {
    text = text.substr(0, text.find('#'));
    if (text.find_first_not_of(" \t\f") == std::string::npos) continue;
    out.clear();
    out.str(text);
    return true;
  }
  return false;
}

}  // namespace

ObjMesh read_off(const std::string& path) {
  TextLines in(path);
  std::istringstream s;
  std::string head;
  if (!content_line(in, s) || !(s >> head) || head != "OFF") fail(path, in.line(), "not an OFF file");
  long nv = 0, nf = 0;
  if (!(s >> nv) && !(content_line(in, s) && s >> nv)) fail(path, in.line(), "missing counts");
  if (!(s >> nf) || nv < 0 || nf < 0) fail(path, in.line(), "bad vertex or face count");
  // A vertex line takes at least 6 bytes ("0 0 0\n"), a triangle 8: a header claiming more
  // of either than the file could hold is refused before its arrays are allocated (a file cut
  // short otherwise gets the line where it ends).
  const double bytes = double(in.bytes());
  if (nv > std::numeric_limits<int>::max() || double(nv) * 6 > bytes || double(nf) * 8 > bytes)
    fail(path, in.line(), "the header's " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                       " faces cannot fit in the file's " + std::to_string(std::llround(bytes)) + " bytes");
  std::vector<std::array<double, 3>> verts(nv);
  Report report;
  for (long v = 0; v < nv; ++v)
    if (!content_line(in, s) || !read_point(s, path, in.line(), int(v), verts[v], report))
      fail(path, in.line(), "a vertex needs three coordinates");
  std::vector<std::array<int, 3>> tris;
  for (long f = 0; f < nf; ++f) {
    int k = 0;
    if (!content_line(in, s) || !(s >> k) || k < 3) fail(path, in.line(), "a face needs at least three vertices");
    std::vector<int> ids(k);
    for (int& i : ids)  // colour values may follow the indices
      if (!(s >> i) || i < 0 || i >= nv) fail(path, in.line(), "vertex index missing or out of range");
    for (int j = 1; j + 1 < k; ++j) tris.push_back({ids[0], ids[j], ids[j + 1]});
  }
  return {to_matrix(verts), to_matrix(tris), RowMatrixX2i(0, 2), std::move(report)};
}

ObjMesh read_mesh(const std::string& path) {
  const size_t dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == "off" ? read_off(path) : read_obj(path);
}

RowMatrixX2i read_edge_pairs(const std::string& path) {
  TextLines in(path);
  std::vector<std::array<int, 2>> pairs;
  std::string text;
  while (in.next(text)) {
    text = text.substr(0, text.find('#'));
    std::istringstream s(text);
    std::array<long long, 2> e;
    std::string rest;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!(s >> e[0] >> e[1]) || (s >> rest)) fail(path, in.line(), "expected two vertex indices 'i j'");
    try {
      pairs.push_back({checked_index(e[0]), checked_index(e[1])});
    } catch (const std::out_of_range&) {
      fail(path, in.line(), "vertex index out of range in '" + shown(text) + "'");
    }
  }
  return to_matrix(pairs);
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target = fs::is_symlink(path, ec) ? fs::weakly_canonical(path, ec) : fs::path(path);
  const fs::file_status old = fs::status(target, ec);
  if (fs::exists(old) && !fs::is_regular_file(old)) return write(path);
  // Hidden, and with the target's extension, which some writers go by.
  const std::string ext = target.extension().string();
  std::string temp = (target.parent_path() / ("." + target.stem().string() + ".tmp-XXXXXX" + ext)).string();
  const int fd = mkstemps(temp.data(), int(ext.size()));
  if (fd < 0) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
  mode_t mode = 0666;
  if (fs::exists(old)) {
    mode = mode_t(old.permissions()) & 07777;
  } else {
    const mode_t mask = umask(0);
    umask(mask);
    mode &= ~mask;
  }
  const bool chmodded = fchmod(fd, mode) == 0;
  close(fd);
  try {
    if (!chmodded) throw std::runtime_error(path + ": cannot write");
    write(temp);
    fs::rename(temp, target);
  } catch (const std::exception& e) {
    fs::remove(temp, ec);
    std::string what = e.what();  // about the temporary: say the path
    for (size_t at; (at = what.find(temp)) != std::string::npos;) what.replace(at, temp.size(), path);
    throw std::runtime_error(what);
  }
}

namespace {

// Polygons, lines and (optionally) one texture coordinate per polygon corner, in corner order.
void write_obj_file(const std::string& path, const RowMatrixX3d& V,
                    const std::vector<std::vector<int>>& polygons, const RowMatrixX2i& lines,
                    const Eigen::MatrixXd* corner_uv) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw std::runtime_error(path + ": cannot write");
  for (int v = 0; v < V.rows(); ++v)
    std::fprintf(out, "v %.17g %.17g %.17g\n", V(v, 0), V(v, 1), V(v, 2));
  if (corner_uv)
    for (int k = 0; k < corner_uv->rows(); ++k)
      std::fprintf(out, "vt %.17g %.17g\n", (*corner_uv)(k, 0), (*corner_uv)(k, 1));
  int corner = 0;
  for (const auto& poly : polygons) {
    std::fputc('f', out);
    for (int v : poly) {
      if (corner_uv) std::fprintf(out, " %d/%d", v + 1, ++corner);
      else std::fprintf(out, " %d", v + 1);
    }
    std::fputc('\n', out);
  }
  for (int l = 0; l < lines.rows(); ++l)
    std::fprintf(out, "l %d %d\n", lines(l, 0) + 1, lines(l, 1) + 1);
  const bool failed = std::ferror(out);
  if (std::fclose(out) != 0 || failed) throw std::runtime_error(path + ": write failed (" + std::strerror(errno) + ")");
}

std::vector<std::vector<int>> triangles(const RowMatrixX3i& F) {
  std::vector<std::vector<int>> polys(F.rows());
  for (int f = 0; f < F.rows(); ++f) polys[f] = {F(f, 0), F(f, 1), F(f, 2)};
  return polys;
}

}  // namespace

void write_obj(const std::string& path, const RowMatrixX3d& V,
               const std::vector<std::vector<int>>& polygons, const RowMatrixX2i& lines) {
  write_atomically(path, [&](const std::string& temp) { write_obj_file(temp, V, polygons, lines, nullptr); });
}

void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F,
               const RowMatrixX2i& lines) {
  write_atomically(path, [&](const std::string& temp) { write_obj_file(temp, V, triangles(F), lines, nullptr); });
}

void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F,
               const Eigen::MatrixXd& corner_uv) {
  if (corner_uv.rows() != 3 * F.rows() || corner_uv.cols() != 2)
    throw std::invalid_argument(path + ": need one uv per triangle corner");
  write_atomically(path, [&](const std::string& temp) {
    write_obj_file(temp, V, triangles(F), RowMatrixX2i(), &corner_uv);
  });
}

}  // namespace polycube
