// Mesh files: OFF as in CGAL's data (comments, polygons, colours), read_mesh's dispatch by
// suffix, a clear error naming the file and line for every malformed OFF, any line ends, and
// writes that are whole or leave the old file.
#include "polycube/obj_io.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace polycube {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

// The message of the std::runtime_error that f() throws; a failure saying `accepted` when it
// throws none.
template <class F>
std::string error_of(F&& f, const std::string& accepted) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << accepted;
  return "";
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
    const std::string e = error_of([&] { read_off(path); }, std::string("accepted: ") + text);
    EXPECT_NE(e.find(what), std::string::npos) << e;
    EXPECT_NE(e.find(path + ":"), std::string::npos) << e;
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
  const std::string e = error_of([&] { read_edge_pairs(pairs); }, "accepted an index beyond int");
  EXPECT_NE(e.find(pairs + ":2:"), std::string::npos) << e;
}

TEST(OffIo, HeaderClaimingMoreThanTheFileHoldsIsRefusedAtOnce) {
  const std::string path = write_file("polycube_io_huge.off", "OFF\n2000000000 1 0\n0 0 0\n");
  const std::string e = error_of([&] { read_off(path); }, "accepted");
  EXPECT_NE(e.find("cannot fit"), std::string::npos) << e;
}

TEST(ObjIo, DirectoryIsNoMesh) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  for (const std::string& p : {dir, dir + "/."}) {
    const std::string e = error_of([&] { read_mesh(p); }, "read a directory");
    EXPECT_NE(e.find("is a directory"), std::string::npos) << e;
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

TEST(ObjIo, AnyLineEndsAndAByteOrderMarkReadTheSame) {
  const std::string lf = "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nl 1 2\n";
  const ObjMesh ref = read_obj(write_file("polycube_io_lf.obj", lf));
  for (const std::string& end : {std::string("\r"), std::string("\r\n")})
    for (const std::string& bom : {std::string(), std::string("\xEF\xBB\xBF")}) {
      std::string text = bom;
      for (char c : lf) text += c == '\n' ? end : std::string(1, c);
      const ObjMesh m = read_obj(write_file("polycube_io_ends.obj", text));
      EXPECT_EQ(m.V, ref.V);
      EXPECT_EQ(m.F, ref.F);
      EXPECT_EQ(m.lines, ref.lines);
    }
  // Line numbers count CR-only lines too.
  const std::string e =
      error_of([] { read_obj(write_file("polycube_io_cr.obj", "v 0 0 0\rv 1 0\r")); }, "accepted two coordinates");
  EXPECT_NE(e.find(":2: a vertex needs three coordinates"), std::string::npos) << e;
  const ObjMesh off = read_off(write_file("polycube_io_cr.off", "OFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r"));
  EXPECT_EQ(off.F.rows(), 1);
}

TEST(ObjIo, BinaryDataIsRefusedWithItsLine) {
  const std::pair<const char*, std::string> cases[] = {{"polycube_io_bin.obj", std::string("v 0 0 0\nv 1\0 0\n", 15)},
                                                       {"polycube_io_bin.off", "OFF\n\x01\x02\n"},
                                                       {"polycube_io_bin.txt", "0 1\n\x7f\n"}};
  for (const auto& [file, text] : cases) {
    const std::string path = write_file(file, text);
    const std::string e = error_of(
        [&] {
          if (path.size() > 4 && path.substr(path.size() - 4) == ".txt") read_edge_pairs(path);
          else read_mesh(path);
        },
        std::string("accepted binary data: ") + file);
    EXPECT_NE(e.find(path + ":2: binary data (byte 0x"), std::string::npos) << e;
  }
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ObjIo, AWriteThatFailsLeavesTheOldFileAndNoTemporary) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "polycube_io_atomic";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directory(dir);
  const std::string path = (dir / "out.obj").string();
  std::ofstream(path) << "old\n";
  chmod(path.c_str(), 0640);
  const std::string e = error_of(
      [&] {
        write_atomically(path, [](const std::string& temp) {
          std::ofstream(temp) << "half of it";
          throw std::runtime_error(temp + ": write failed");
        });
      },
      "the failure was swallowed");
  EXPECT_EQ(e, path + ": write failed");  // named by its path, not the temporary's
  EXPECT_EQ(read_all(path), "old\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  // A complete write replaces it, keeping its permissions; through a link, the link stays.
  const RowMatrixX3d V = RowMatrixX3d::Identity(3, 3);
  RowMatrixX3i F(1, 3);
  F << 0, 1, 2;
  write_obj(path, V, F, RowMatrixX2i());
  EXPECT_EQ(read_obj(path).V, V);
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write | std::filesystem::perms::group_read);
  const std::string link = (dir / "link.obj").string();
  std::filesystem::create_symlink(path, link);
  write_atomically(link, [](const std::string& temp) { std::ofstream(temp) << "new\n"; });
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_EQ(read_all(path), "new\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 2);
  // No directory to write in: the path is named.
  EXPECT_THROW(write_atomically((dir / "no" / "x.obj").string(), [](const std::string&) {}), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace polycube
