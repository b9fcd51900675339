// Mesh files: OFF as in CGAL's data (comments, polygons, colours), read_mesh's dispatch by
// suffix, and a clear error naming the file and line for every malformed OFF.
#include "polycube/obj_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace polycube {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(OffIo, PolygonsAreFannedAndCommentsSkipped) {
  const std::string path = write_file("polycube_io_test.off",
                                      "OFF # a square pyramid\n\n5 2 0\n"
                                      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1 # apex\n"
                                      "4 3 2 1 0 255 0 0\n3 0 1 4\n");
  const ObjMesh m = read_off(path);
  ASSERT_EQ(m.V.rows(), 5);
  EXPECT_EQ(m.V(4, 2), 1.0);
  ASSERT_EQ(m.F.rows(), 3);  // the quad as two triangles, then the triangle
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(3, 2, 1));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(3, 1, 0));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(m.lines.rows(), 0);
  EXPECT_EQ(read_mesh(path).F, m.F);  // by the suffix
}

TEST(OffIo, CountsOnTheirOwnLine) {
  const ObjMesh m = read_off(write_file("polycube_io_counts.off", "OFF\n3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(m.F.rows(), 1);
}

TEST(OffIo, MalformedFilesNameTheLine) {
  const std::pair<const char*, const char*> bad[] = {
      {"OBJ\n", "not an OFF file"},
      {"OFF\n", "missing counts"},
      {"OFF 3 -1 0\n", "bad vertex or face count"},
      {"OFF 3 1 0\n0 0 0\n1 0\n", "three coordinates"},
      {"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least three vertices"},
      {"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "out of range"},
      {"OFF 3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "at least three vertices"},  // face missing
  };
  for (const auto& [text, what] : bad) {
    const std::string path = write_file("polycube_io_bad.off", text);
    try {
      read_off(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_mesh("/nonexistent/mesh.off"), std::runtime_error);
}

TEST(ObjIo, IndicesBeyondIntAreRefusedNotWrapped) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (const std::string bad : {"f 1 2 4294967299\n", "f 1 2 3\nl 1 4294967298\n", "f 1 2 3x\n"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(read_obj(write_file("polycube_io_wrap.obj", tri + bad)), std::runtime_error);
  }
  const std::string pairs = write_file("polycube_io_wrap.txt", "0 1\n1 4294967298\n");
  try {
    read_edge_pairs(pairs);
    ADD_FAILURE() << "accepted an index beyond int";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(pairs + ":2:"), std::string::npos) << e.what();
  }
}

TEST(OffIo, HeaderClaimingMoreThanTheFileHoldsIsRefusedAtOnce) {
  const std::string path = write_file("polycube_io_huge.off", "OFF\n2000000000 1 0\n0 0 0\n");
  try {
    read_off(path);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot fit"), std::string::npos) << e.what();
  }
}

TEST(ObjIo, DirectoryIsNoMesh) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  for (const std::string& p : {dir, dir + "/."}) {
    try {
      read_mesh(p);
      ADD_FAILURE() << "read a directory";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
    }
  }
}

TEST(ObjIo, NonFiniteCoordinatesNameTheVertexLineAndText) {
  for (const std::string bad : {"nan", "NaN", "inf", "-inf", "1e400", "-1e400"}) {
    SCOPED_TRACE(bad);
    const std::string path = write_file("polycube_io_nan.obj", "# one bad vertex\nv 0 0 0\nv 1 " + bad +
                                                                   " 2\nv 0 1 0\nf 1 2 3\n");
    const ObjMesh m = read_obj(path);
    ASSERT_EQ(m.V.rows(), 3);
    ASSERT_EQ(m.report.errors.size(), 1u);
    const Error& e = m.report.errors[0];
    EXPECT_EQ(e.code, ErrorCode::NonFiniteCoordinate);
    EXPECT_EQ(e.vertices, std::vector<int>{1});
    EXPECT_NE(e.message.find(path + ":3: vertex 1 "), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("'" + bad + "'"), std::string::npos) << e.message;
  }
  const ObjMesh off = read_off(write_file("polycube_io_nan.off", "OFF\n3 1 0\n0 0 0\n0 0 0\n0 1e400 inf\n3 0 1 2\n"));
  ASSERT_EQ(off.report.errors.size(), 1u);  // one error per vertex, naming its first bad number
  EXPECT_EQ(off.report.errors[0].vertices, std::vector<int>{2});
  EXPECT_NE(off.report.errors[0].message.find(":5: vertex 2 (0-based) has a non-finite coordinate '1e400'"),
            std::string::npos) << off.report.errors[0].message;
}

TEST(ObjIo, FiniteNumbersReadAsBefore) {
  const ObjMesh m = read_obj(write_file("polycube_io_ok.obj", "v +1 1e-400 -2.5E1 0.5\nv 0 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_TRUE(m.report.ok());
  EXPECT_EQ(m.V.row(0), Eigen::RowVector3d(1, 0, -25));  // underflow is 0; a 4th (w) is ignored
  EXPECT_THROW(read_obj(write_file("polycube_io_bad.obj", "v 1 2x 3\n")), std::runtime_error);
}

}  // namespace
}  // namespace polycube
