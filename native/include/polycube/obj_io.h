// Wavefront OBJ with seams: `v`, `f` (polygons fan-triangulated on read) and `l` elements;
// OFF (Object File Format, as in CGAL's data) read without seams.
#pragma once

#include "polycube/types.h"

#include <functional>
#include <string>

namespace polycube {

struct ObjMesh {
  RowMatrixX3d V;       // #V by 3
  RowMatrixX3i F;       // #F by 3
  RowMatrixX2i lines;   // #L by 2 vertex pairs from `l` elements (polylines split)
  // A non-finite coordinate (nan, inf, or beyond double's range) is read as such and reported
  // here: NonFiniteCoordinate naming the vertex, with the file, line and text in the message.
  Report report;
};

// Throws std::runtime_error with the file name and line on unreadable input. Every reader takes
// any line ends (\n, \r\n, \r), skips a UTF-8 byte order mark and refuses binary data (a
// control character other than tab or form feed) with its line.
ObjMesh read_obj(const std::string& path);
// OFF: header "OFF", vertex and face counts, vertices, faces "k i_1 .. i_k" (0-based, polygons
// fanned, colours after the indices ignored). lines is empty. Throws like read_obj.
ObjMesh read_off(const std::string& path);
// read_off for a ".off" name (any case), read_obj otherwise.
ObjMesh read_mesh(const std::string& path);
// Seams from a text file: one 0-based "i j" vertex pair per line; '#' starts a comment.
RowMatrixX2i read_edge_pairs(const std::string& path);

// Writes `path` through write(temporary): a file beside it (beside a link's target, so the link
// stays) renamed over it once complete, so a write that fails or is interrupted leaves the old
// file as it was and no temporary behind. The new file keeps the old one's permissions (0666 less
// the umask for a new one). A path that exists and is no regular file (/dev/stdout, a pipe) is
// written in place. Throws std::runtime_error naming the path when it cannot write.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// The writers below write atomically (write_atomically).
// polygons: lists of vertex ids (any size >= 3); lines: #L by 2. Full double precision.
void write_obj(const std::string& path, const RowMatrixX3d& V,
               const std::vector<std::vector<int>>& polygons, const RowMatrixX2i& lines);
void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F,
               const RowMatrixX2i& lines);
// Triangles with per-corner texture coordinates: corner_uv 3#F by 2 (row 3f + i is corner i of
// triangle f), written as `vt` and `f v/vt`.
void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F,
               const Eigen::MatrixXd& corner_uv);

}  // namespace polycube
