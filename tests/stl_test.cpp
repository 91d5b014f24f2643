// STL geometry: ASCII and binary reading and writing, binary/ASCII detection,
// placement transforms, error reports, degenerate triangles, vertex welding,
// and the mesh checks (area, closedness, rim).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

#include "core/error.hpp"
#include "io/stl.hpp"
#include "walls/mesh_tools.hpp"
#include "walls/triangle_mesh.hpp"

namespace demix {
namespace {

namespace fs = std::filesystem;

class StlFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("demix_stl_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = path(name);
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }

 private:
  fs::path dir_;
};

// Unit cube [0,1]^3, vertex i at (i&1, i>>1&1, i>>2&1), faces counter-clockwise
// seen from outside.
TriangleMesh cube(bool with_top = true) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  const std::array<std::array<int, 4>, 6> faces{{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                 {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (int f = 0; f < 6; ++f) {
    if (!with_top && f == 1) continue;
    const auto& q = faces[f];
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// Icosphere of radius r: an icosahedron with each triangle split in four,
// `levels` times, vertices pushed onto the sphere.
TriangleMesh icosphere(int levels, double r) {
  const double p = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  for (const Vec3& v : {Vec3{-1, p, 0}, Vec3{1, p, 0}, Vec3{-1, -p, 0}, Vec3{1, -p, 0}, Vec3{0, -1, p},
                        Vec3{0, 1, p}, Vec3{0, -1, -p}, Vec3{0, 1, -p}, Vec3{p, 0, -1}, Vec3{p, 0, 1},
                        Vec3{-p, 0, -1}, Vec3{-p, 0, 1}})
    m.vertices.push_back(normalized(v) * r);
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back(normalized(m.vertices[a] + m.vertices[b]) * r);
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<std::array<std::int32_t, 3>> next;
    for (const auto& t : m.triangles) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = next;
  }
  return m;
}

// The mesh with its vertices renumbered in order of first use by the
// triangles: the order read_stl returns.
TriangleMesh first_use_order(const TriangleMesh& m) {
  TriangleMesh out;
  std::vector<int> renumber(m.vertices.size(), -1);
  for (const auto& t : m.triangles) {
    std::array<std::int32_t, 3> r{};
    for (int c = 0; c < 3; ++c) {
      if (renumber[t[c]] < 0) {
        renumber[t[c]] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(m.vertices[t[c]]);
      }
      r[c] = renumber[t[c]];
    }
    out.triangles.push_back(r);
  }
  return out;
}

std::string facet(const Vec3& a, const Vec3& b, const Vec3& c) {
  std::ostringstream s;
  s.precision(17);
  s << "facet normal 0 0 0\n outer loop\n";
  for (const Vec3& v : {a, b, c}) s << "  vertex " << v.x << ' ' << v.y << ' ' << v.z << '\n';
  s << " endloop\nendfacet\n";
  return s.str();
}

// A binary STL of the given triangles, with the given header text and count.
std::string binary_stl(const std::string& header, const std::vector<std::array<Vec3, 3>>& tris, std::uint32_t count) {
  std::string s = header;
  s.resize(80, ' ');
  auto put32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  put32(count);
  for (const auto& t : tris) {
    for (int c = 0; c < 3; ++c) put32(0);  // normal
    for (const Vec3& v : t)
      for (int c = 0; c < 3; ++c) put32(std::bit_cast<std::uint32_t>(static_cast<float>(v[c])));
    s.append(2, '\0');
  }
  return s;
}

const std::vector<std::array<Vec3, 3>> kSquare{{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}},
                                               {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}}};

// Runs f, expects an InputError, returns it.
template <class F>
InputError input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError({}, "none");
}

// ------------------------------------------------------------ round trips

TEST_F(StlFiles, StlAsciiRoundTripCube) {
  const TriangleMesh m = cube();
  write_stl(path("cube.stl"), m, false, "unit cube");
  EXPECT_FALSE(fs::exists(path("cube.stl.tmp")));
  const StlReadResult r = read_stl(path("cube.stl"));
  const TriangleMesh expect = first_use_order(m);
  EXPECT_EQ(r.mesh.vertices, expect.vertices);
  EXPECT_EQ(r.mesh.triangles, expect.triangles);
  EXPECT_EQ(r.dropped_degenerate, 0u);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_DOUBLE_EQ(mesh_area(r.mesh), 6.0);
  EXPECT_TRUE(is_closed(r.mesh));

  std::ifstream in(path("cube.stl"));
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "solid unit cube");
}

TEST_F(StlFiles, StlAsciiNormalsPointOutward) {
  write_stl(path("cube.stl"), cube(), false);
  std::ifstream in(path("cube.stl"));
  std::string word;
  std::vector<Vec3> normals, verts;
  while (in >> word) {
    Vec3 v;
    if (word == "normal") {
      in >> v.x >> v.y >> v.z;
      normals.push_back(v);
    } else if (word == "vertex") {
      in >> v.x >> v.y >> v.z;
      verts.push_back(v);
    }
  }
  ASSERT_EQ(normals.size(), 12u);
  ASSERT_EQ(verts.size(), 36u);
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const Vec3 centroid = (verts[3 * k] + verts[3 * k + 1] + verts[3 * k + 2]) / 3.0;
    EXPECT_NEAR(norm(normals[k]), 1.0, 1e-15);
    EXPECT_GT(dot(normals[k], centroid - Vec3{0.5, 0.5, 0.5}), 0.0) << "facet " << k;
  }
}

TEST_F(StlFiles, StlBinaryRoundTripSphere) {
  const TriangleMesh m = icosphere(2, 0.05);
  ASSERT_EQ(m.triangles.size(), 320u);
  write_stl(path("sphere.stl"), m, true);
  EXPECT_EQ(fs::file_size(path("sphere.stl")), 84u + 50u * 320u);
  const StlReadResult r = read_stl(path("sphere.stl"));
  const TriangleMesh expect = first_use_order(m);
  ASSERT_EQ(r.mesh.vertices.size(), expect.vertices.size());
  EXPECT_EQ(r.mesh.vertices.size(), 162u);
  EXPECT_EQ(r.mesh.triangles, expect.triangles);
  for (std::size_t i = 0; i < expect.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(r.mesh.vertices[i][c], expect.vertices[i][c], 1e-8) << "vertex " << i;
  EXPECT_NEAR(mesh_area(r.mesh), mesh_area(m), 1e-6 * mesh_area(m));
  EXPECT_TRUE(is_closed(r.mesh));
  EXPECT_EQ(r.dropped_degenerate, 0u);

  std::ifstream in(path("sphere.stl"), std::ios::binary);
  std::string head(5, '\0');
  in.read(head.data(), 5);
  EXPECT_NE(head, "solid");
}

TEST_F(StlFiles, StlAsciiRoundTripSphereIsExact) {
  const TriangleMesh m = icosphere(1, 0.05);
  write_stl(path("sphere.stl"), m, false);
  const StlReadResult r = read_stl(path("sphere.stl"));
  const TriangleMesh expect = first_use_order(m);
  EXPECT_EQ(r.mesh.vertices, expect.vertices);  // shortest round-trip numbers: same doubles
  EXPECT_EQ(r.mesh.triangles, expect.triangles);
  EXPECT_DOUBLE_EQ(mesh_area(r.mesh), mesh_area(m));
}

// --------------------------------------------------------------- detection

TEST_F(StlFiles, StlBinaryWhoseHeaderBeginsWithSolidIsReadAsBinary) {
  const std::string p = write("solid_header.stl", binary_stl("solid exported by some CAD tool", kSquare, 2));
  const StlReadResult r = read_stl(p);
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  EXPECT_EQ(r.mesh.vertices.size(), 4u);
  EXPECT_DOUBLE_EQ(mesh_area(r.mesh), 1.0);
}

TEST_F(StlFiles, StlBinaryWithSolidHeaderAndWrongCountIsReportedAsBinary) {
  const std::string p = write("solid_header.stl", binary_stl("solid exported", kSquare, 3));
  const InputError e = input_error([&] { read_stl(p); });
  EXPECT_EQ(e.place().file, p);
  EXPECT_EQ(e.place().key, "triangle 3");
  EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("read as binary"), std::string::npos) << e.what();
}

TEST_F(StlFiles, StlAsciiToleratesCaseWhitespaceAndSeveralSolids) {
  const std::string text =
      "\xEF\xBB\xBFSOLID first part\r\n"
      "\tFacet Normal 0 0 1 Outer Loop vertex 0 0 0 vertex +1 0 0 vertex 1 1 0 EndLoop EndFacet\r\n"
      "endsolid first part\r\n"
      "solid\n"
      "  facet normal 0 0 1\n    outer   loop\n      vertex 0 0 0\n   vertex 1.0e0 1 0\n"
      "      vertex 0 1e0 -0\n    endloop\n  endfacet\n"
      "endsolid\n\n";
  const StlReadResult r = read_stl(write("two.stl", text));
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  EXPECT_EQ(r.mesh.vertices.size(), 4u);
  EXPECT_DOUBLE_EQ(mesh_area(r.mesh), 1.0);
  EXPECT_TRUE(r.warnings.empty());
}

// --------------------------------------------------------------- transforms

TEST_F(StlFiles, StlTransformScalesRotatesThenTranslates) {
  // A triangle in millimetres.
  const std::string p =
      write("mm.stl", "solid mm\n" + facet({1000, 0, 0}, {0, 1000, 0}, {0, 0, 1000}) + "endsolid mm\n");
  StlTransform t;
  t.scale = 0.001;
  t.rotate_axis = {0, 0, 2};  // need not be a unit vector
  t.rotate_degrees = 90;
  t.translate = {1, 2, 3};
  const StlReadResult r = read_stl(p, t);
  ASSERT_EQ(r.mesh.vertices.size(), 3u);
  // (1000,0,0) mm -> (1,0,0) m -> rotated (0,1,0) -> translated (1,3,3).
  EXPECT_EQ(r.mesh.vertices[0], (Vec3{1, 3, 3}));
  EXPECT_EQ(r.mesh.vertices[1], (Vec3{0, 2, 3}));  // (0,1,0) -> (-1,0,0)
  EXPECT_EQ(r.mesh.vertices[2], (Vec3{1, 2, 4}));  // on the axis
}

TEST_F(StlFiles, StlTransformGeneralAngleAboutX) {
  const std::string p = write("t.stl", "solid\n" + facet({0, 1, 0}, {0, 0, 1}, {1, 0, 0}) + "endsolid\n");
  StlTransform t;
  t.rotate_axis = {1, 0, 0};
  t.rotate_degrees = -30;
  const StlReadResult r = read_stl(p, t);
  const double a = -30 * std::numbers::pi / 180;
  EXPECT_NEAR(r.mesh.vertices[0].y, std::cos(a), 1e-15);
  EXPECT_NEAR(r.mesh.vertices[0].z, std::sin(a), 1e-15);
  EXPECT_NEAR(r.mesh.vertices[1].y, -std::sin(a), 1e-15);
  EXPECT_NEAR(r.mesh.vertices[1].z, std::cos(a), 1e-15);
  EXPECT_EQ(r.mesh.vertices[2], (Vec3{1, 0, 0}));
}

TEST_F(StlFiles, StlInvalidTransformIsAnInputError) {
  const std::string p = write("t.stl", "solid\n" + facet({0, 1, 0}, {0, 0, 1}, {1, 0, 0}) + "endsolid\n");
  StlTransform t;
  t.scale = 0;
  EXPECT_THROW(read_stl(p, t), InputError);
  t.scale = 1;
  t.rotate_axis = {0, 0, 0};
  t.rotate_degrees = 10;
  EXPECT_THROW(read_stl(p, t), InputError);
}

// ------------------------------------------------------------------ errors

struct AsciiCase {
  const char* name;
  std::string text;
  int line;
  int column;  // 0: not checked
  const char* says;
};

TEST_F(StlFiles, StlAsciiErrorsNameFileLineAndProblem) {
  const std::string head = "solid s\nfacet normal 0 0 1\nouter loop\n";
  const std::vector<AsciiCase> cases{
      {"truncated", head + "vertex 0 0 0\nvertex 1 0 0\n", 6, 0, "truncated"},
      {"no_endsolid", "solid s\n" + facet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 0, 0, "truncated"},
      {"non_numeric", head + "vertex 0 0 0\nvertex 1 abc 0\n", 5, 10, "expected a number for the y coordinate"},
      {"comma", head + "vertex 0,5 0 0\n", 4, 8, "expected a number"},
      {"nan", head + "vertex nan 0 0\n", 4, 8, "not a finite number"},
      {"inf", head + "vertex 0 0 -inf\n", 4, 12, "not a finite number"},
      {"overflow", head + "vertex 0 1e999 0\n", 4, 10, "beyond the range"},
      {"four_vertices", head + "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\n", 7, 1,
       "more than 3 vertex lines"},
      {"two_vertices", head + "vertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid s\n", 6, 1,
       "has 2 vertex lines"},
      {"missing_endloop", head + "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendfacet\nendsolid\n", 7, 1,
       "missing 'endloop'"},
      {"missing_endfacet", head + "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nfacet\n", 8, 1,
       "missing 'endfacet'"},
      {"missing_normal", "solid s\nfacet outer loop\n", 2, 7, "expected 'normal'"},
      {"garbage", "solid s\nfacets normal 0 0 1\n", 2, 1, "expected 'facet' or 'endsolid'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string p = write(std::string(c.name) + ".stl", c.text);
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().file, p);
    if (c.line > 0) {
      EXPECT_EQ(e.place().line, c.line) << e.what();
    } else {
      EXPECT_GT(e.place().line, 0) << e.what();
    }
    if (c.column > 0) {
      EXPECT_EQ(e.place().column, c.column) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(p + ":", 0), 0u) << e.what();
  }
}

TEST_F(StlFiles, StlBinaryErrorsNameFileTriangleAndProblem) {
  {
    const std::string p = write("short.stl", std::string("\x01\x02\x03", 3));
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().file, p);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("84 bytes"), std::string::npos) << e.what();
  }
  {  // header says 3, two records present
    std::string bytes = binary_stl("binary", kSquare, 3);
    const std::string p = write("truncated.stl", bytes);
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().key, "triangle 3");
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("triangle 3"), std::string::npos) << e.what();
    // cut in the middle of the second record
    bytes = binary_stl("binary", kSquare, 2);
    bytes.resize(bytes.size() - 20);
    const std::string q = write("cut.stl", bytes);
    const InputError f = input_error([&] { read_stl(q); });
    EXPECT_EQ(f.place().key, "triangle 2");
    EXPECT_NE(std::string(f.what()).find("incomplete"), std::string::npos) << f.what();
  }
  {  // header says 1, two records present
    const std::string p = write("mismatch.stl", binary_stl("binary", kSquare, 1));
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().file, p);
    EXPECT_EQ(e.place().key, "triangle 2");
    EXPECT_NE(std::string(e.what()).find("count mismatch"), std::string::npos) << e.what();
  }
  {  // NaN in the second triangle
    auto tris = kSquare;
    tris[1][2].y = std::numeric_limits<double>::quiet_NaN();
    const std::string p = write("nan.stl", binary_stl("binary", tris, 2));
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().key, "triangle 2");
    EXPECT_NE(std::string(e.what()).find("triangle 2: the y coordinate of vertex 3 is NaN"), std::string::npos)
        << e.what();
  }
  {  // infinity
    auto tris = kSquare;
    tris[0][0].x = std::numeric_limits<double>::infinity();
    const std::string p = write("inf.stl", binary_stl("binary", tris, 2));
    const InputError e = input_error([&] { read_stl(p); });
    EXPECT_EQ(e.place().key, "triangle 1");
    EXPECT_NE(std::string(e.what()).find("infinite"), std::string::npos) << e.what();
  }
}

TEST_F(StlFiles, StlMissingOrEmptyFileIsAnInputError) {
  const InputError e = input_error([&] { read_stl(path("absent.stl")); });
  EXPECT_EQ(e.place().file, path("absent.stl"));
  const std::string p = write("empty.stl", "");
  const InputError f = input_error([&] { read_stl(p); });
  EXPECT_NE(std::string(f.what()).find("empty"), std::string::npos) << f.what();
  const std::string q = write("text.stl", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" + std::string(100, ' '));
  const InputError g = input_error([&] { read_stl(q); });
  EXPECT_NE(std::string(g.what()).find("does not begin with 'solid'"), std::string::npos) << g.what();
}

// -------------------------------------------------------------- degenerate

TEST_F(StlFiles, StlDegenerateTrianglesAreDroppedAndCounted) {
  const std::string text = "solid s\n" + facet({0, 0, 0}, {1, 0, 0}, {1, 1, 0}) +  // 1: good, lines 2-8
                           facet({0, 0, 0}, {1, 0, 0}, {1, 0, 0}) +                  // 2: repeated vertex
                           facet({0, 0, 0}, {0.5, 0.5, 0}, {1, 1, 0}) +              // 3: collinear
                           facet({0, 0, 0}, {1, 1, 0}, {0, 1, 0}) +                  // 4: good
                           facet({0, 0, 0}, {1, 1e-13, 0}, {1, 0, 0}) +              // 5: sliver, area 5e-14
                           "endsolid s\n";
  const StlReadResult r = read_stl(write("degenerate.stl", text));
  EXPECT_EQ(r.dropped_degenerate, 3u);
  EXPECT_EQ(r.mesh.triangles.size(), 2u);
  EXPECT_EQ(r.mesh.vertices.size(), 4u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("dropped 3 degenerate triangles"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("triangle 2 (line 9), 3 (line 16), 5 (line 30)"), std::string::npos)
      << r.warnings[0];
}

TEST_F(StlFiles, StlTrianglesCollapsedByTheWeldAreDroppedAndCounted) {
  // Triangle 2 has a 0.05 m side: kept as a triangle, collapsed by a 0.1 m weld.
  const std::string text = "solid s\n" + facet({0, 0, 0}, {1, 0, 0}, {1, 1, 0}) +
                           facet({2, 0, 0}, {2.05, 0, 0}, {2, 1, 0}) + "endsolid s\n";
  const std::string p = write("weld.stl", text);
  EXPECT_EQ(read_stl(p).dropped_degenerate, 0u);
  const StlReadResult r = read_stl(p, {}, 0.1);
  EXPECT_EQ(r.dropped_degenerate, 1u);
  EXPECT_EQ(r.mesh.triangles.size(), 1u);
  EXPECT_EQ(r.mesh.vertices.size(), 3u);  // no vertex left over from the dropped triangle
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("triangle 2 (line 9)"), std::string::npos) << r.warnings[0];
}

TEST_F(StlFiles, StlManyDegenerateTrianglesAreListedBriefly) {
  std::string text = "solid s\n" + facet({0, 0, 0}, {1, 0, 0}, {1, 1, 0});
  for (int k = 0; k < 8; ++k) text += facet({0, 0, 0}, {0, 0, 0}, {1, 1, 0});
  text += "endsolid s\n";
  const StlReadResult r = read_stl(write("many.stl", text));
  EXPECT_EQ(r.dropped_degenerate, 8u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("and 3 more"), std::string::npos) << r.warnings[0];
}

TEST_F(StlFiles, StlWriteRejectsBadMeshesWithoutTouchingTheDisk) {
  TriangleMesh m = cube();
  m.triangles.push_back({0, 1, 8});
  EXPECT_THROW(write_stl(path("bad.stl"), m, false), RunError);
  m = cube();
  m.vertices[3].x = 1e300;
  EXPECT_THROW(write_stl(path("big.stl"), m, true), RunError);
  EXPECT_NO_THROW(write_stl(path("big_ascii.stl"), m, false));
  EXPECT_FALSE(fs::exists(path("bad.stl")));
  EXPECT_FALSE(fs::exists(path("bad.stl.tmp")));
  EXPECT_FALSE(fs::exists(path("big.stl.tmp")));
}

// -------------------------------------------------------------------- weld

TEST(WeldTest, TriangulatedSquareSharesItsVertices) {
  TriangleMesh raw;
  for (const auto& t : kSquare) {
    const auto base = static_cast<std::int32_t>(raw.vertices.size());
    raw.vertices.insert(raw.vertices.end(), t.begin(), t.end());
    raw.triangles.push_back({base, base + 1, base + 2});
  }
  ASSERT_EQ(raw.vertices.size(), 6u);
  const TriangleMesh w = weld(raw, 1e-9);
  const std::vector<Vec3> expect_v{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_EQ(w.vertices, expect_v);
  const std::vector<std::array<std::int32_t, 3>> expect_t{{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(w.triangles, expect_t);
  EXPECT_DOUBLE_EQ(mesh_area(w), 1.0);
}

TEST(WeldTest, MergesWithinToleranceAcrossCellBoundaries) {
  TriangleMesh m;
  m.vertices = {{0.99, 0, 0}, {1.01, 0, 0}, {3, 0, 0}, {3, 1.2, 0}, {0, 5, 0}, {0, 5, 0.9999}};
  const TriangleMesh w = weld(m, 1.0);
  // 0.99 and 1.01 lie in different cells but merge; 1.2 apart does not.
  const std::vector<Vec3> expect{{0.99, 0, 0}, {3, 0, 0}, {3, 1.2, 0}, {0, 5, 0}};
  EXPECT_EQ(w.vertices, expect);
}

TEST(WeldTest, MergesIntoTheFirstOccurrence) {
  TriangleMesh m;
  // B is within 1 of A and merges into A; C is within 1 of B but not of A,
  // and B is no longer an output vertex, so C stays.
  m.vertices = {{0, 0, 0}, {0.8, 0, 0}, {1.6, 0, 0}, {0.1, 0, 0}};
  m.triangles = {{0, 2, 3}, {1, 2, 3}};
  const TriangleMesh w = weld(m, 1.0);
  const std::vector<Vec3> expect{{0, 0, 0}, {1.6, 0, 0}};
  EXPECT_EQ(w.vertices, expect);
  EXPECT_TRUE(w.triangles.empty());  // both collapsed to an edge
}

TEST(WeldTest, DropsTrianglesThatBecomeDegenerate) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1e-7, 0, 0}};
  m.triangles = {{0, 1, 2}, {0, 3, 2}, {3, 1, 2}};
  const TriangleMesh w = weld(m, 1e-6);
  EXPECT_EQ(w.vertices.size(), 3u);
  const std::vector<std::array<std::int32_t, 3>> expect{{0, 1, 2}, {0, 1, 2}};
  EXPECT_EQ(w.triangles, expect);
}

TEST(WeldTest, ZeroToleranceMergesEqualPositionsOnly) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {-0.0, 0, 0}, {1e-300, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 3, 4}, {1, 3, 4}, {2, 3, 4}};
  const TriangleMesh w = weld(m, 0);
  EXPECT_EQ(w.vertices.size(), 4u);
  const std::vector<std::array<std::int32_t, 3>> expect{{0, 2, 3}, {0, 2, 3}, {1, 2, 3}};
  EXPECT_EQ(w.triangles, expect);
}

TEST(WeldTest, IsDeterministicAndIdempotent) {
  const TriangleMesh s = icosphere(2, 1.0);
  TriangleMesh raw;  // every triangle with its own vertices, as in an STL file
  for (const auto& t : s.triangles) {
    const auto base = static_cast<std::int32_t>(raw.vertices.size());
    for (const auto i : t) raw.vertices.push_back(s.vertices[i]);
    raw.triangles.push_back({base, base + 1, base + 2});
  }
  const TriangleMesh a = weld(raw, 1e-9), b = weld(raw, 1e-9);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.vertices.size(), s.vertices.size());
  EXPECT_TRUE(is_closed(a));
  const TriangleMesh c = weld(a, 1e-9);
  EXPECT_EQ(c.vertices, a.vertices);
  EXPECT_EQ(c.triangles, a.triangles);
}

TEST(WeldTest, RejectsIndicesOutsideTheVertices) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}};
  m.triangles = {{0, 1, 2}};
  EXPECT_THROW(weld(m, 1e-9), RunError);
}

// -------------------------------------------------------------- mesh tools

TEST(MeshToolsTest, CubeIsClosedOpenBoxIsNot) {
  EXPECT_TRUE(is_closed(cube()));
  EXPECT_FALSE(is_closed(cube(false)));
  EXPECT_FALSE(is_closed(TriangleMesh{}));
  EXPECT_TRUE(boundary_edges(cube()).empty());
  EXPECT_DOUBLE_EQ(mesh_area(cube()), 6.0);
  EXPECT_DOUBLE_EQ(mesh_area(cube(false)), 5.0);
}

TEST(MeshToolsTest, BoundaryOfAnOpenBoxIsTheRim) {
  const TriangleMesh box = cube(false);
  const auto rim = boundary_edges(box);
  ASSERT_EQ(rim.size(), 4u);
  std::set<std::pair<int, int>> got;
  for (const auto& e : rim) {
    got.insert(std::minmax(e[0], e[1]));
    EXPECT_EQ(box.vertices[e[0]].z, 1.0);
    EXPECT_EQ(box.vertices[e[1]].z, 1.0);
  }
  const std::set<std::pair<int, int>> top{{4, 5}, {5, 7}, {6, 7}, {4, 6}};
  EXPECT_EQ(got, top);
  // The walls' edges run the other way round from the missing lid's
  // (4,5,7,6): consistent orientation, so the rim is the loop 4-6-7-5.
  std::map<int, int> next;
  for (const auto& e : rim) next[e[0]] = e[1];
  EXPECT_EQ(next.size(), 4u);
  EXPECT_EQ(next[4], 6);
  EXPECT_EQ(next[6], 7);
  EXPECT_EQ(next[7], 5);
  EXPECT_EQ(next[5], 4);
}

TEST(MeshToolsTest, EdgeSharedByThreeTrianglesIsNotClosed) {
  TriangleMesh m = cube();
  m.vertices.push_back({0.5, 0.5, 2});
  m.triangles.push_back({4, 5, 8});  // a fin on the top edge 4-5
  EXPECT_FALSE(is_closed(m));
  const auto rim = boundary_edges(m);
  const std::set<std::pair<int, int>> fin{{5, 8}, {4, 8}};
  std::set<std::pair<int, int>> got;
  for (const auto& e : rim) got.insert(std::minmax(e[0], e[1]));
  EXPECT_EQ(got, fin);
}

}  // namespace
}  // namespace demix
