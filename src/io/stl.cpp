#include "io/stl.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>

#include "core/error.hpp"
#include "fmt/format.h"
#include "io/atomic_file.hpp"
#include "walls/mesh_tools.hpp"

namespace demix {
namespace {

// Binary layout (StereoLithography Interface Specification, binary format):
// an 80-byte header, a 4-byte unsigned triangle count, then per triangle
// 50 bytes: normal (3 x float32), vertex 1, 2, 3 (3 x float32 each) and a
// 2-byte "attribute byte count" (to be zero). The specification says "IEEE
// integer and floating point" without a byte order; little-endian is what
// every reader and writer uses.
constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kPreambleBytes = 84;
constexpr std::size_t kRecordBytes = 50;

// Degenerate: area below this times the squared bounding-box diagonal.
constexpr double kRelativeAreaFloor = 1e-12;
// Default weld tolerance relative to the bounding-box diagonal.
constexpr double kRelativeWeld = 1e-9;
// How many triangle numbers a warning lists.
constexpr std::size_t kListed = 5;

struct RawTriangle {
  std::array<Vec3, 3> v;
  int line = 0;  // ASCII: line of its 'facet'; binary: 0
};

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0, ""}, "cannot open the STL file: " + std::string(std::strerror(errno)));
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError({path, 0, 0, ""}, "cannot read the STL file: " + std::string(std::strerror(errno)));
  return data;
}

std::uint32_t le32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) | (std::uint32_t(b[3]) << 24);
}
float le_float(const char* p) { return std::bit_cast<float>(le32(p)); }

void put_le32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}
void put_le_float(std::string& s, float f) { put_le32(s, std::bit_cast<std::uint32_t>(f)); }

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }
bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (lower(a[k]) != lower(b[k])) return false;
  return true;
}
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// Control bytes other than whitespace: never in an ASCII STL, everywhere in
// binary float data.
bool looks_textual(std::string_view data) {
  for (const char ch : data) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 32 && !is_space(ch)) || c == 127) return false;
  }
  return true;
}

std::size_t skip_bom(std::string_view data) { return data.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0; }

bool begins_with_solid(std::string_view data) {
  std::size_t p = skip_bom(data);
  while (p < data.size() && is_space(data[p])) ++p;
  if (!iequals(data.substr(p, 5), "solid")) return false;
  return p + 5 == data.size() || is_space(data[p + 5]);
}

std::string show(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string s(token.substr(0, kMax));
  if (token.size() > kMax) s += "...";
  return "'" + s + "'";
}

// ---------------------------------------------------------------- ASCII ---

// ASCII grammar (StereoLithography Interface Specification, ASCII format):
//   solid name
//     facet normal ni nj nk
//       outer loop
//         vertex v1x v1y v1z
//         vertex v2x v2y v2z
//         vertex v3x v3y v3z
//       endloop
//     endfacet
//   endsolid name
// The specification asks for lower-case keywords and one item per line; this
// reader accepts any case and any whitespace, and several solids in a row.
class AsciiParser {
 public:
  AsciiParser(const std::string& path, std::string_view data) : path_(path), data_(data) {
    pos_ = skip_bom(data);
  }

  std::vector<RawTriangle> parse() {
    std::vector<RawTriangle> tris;
    int solids = 0;
    for (;;) {
      const Token t = next();
      if (t.eof) break;
      if (!iequals(t.text, "solid")) {
        if (solids == 0) fail(t, "expected 'solid' at the start of an ASCII STL file, found " + show(t.text));
        fail(t, "expected 'solid' (another solid) or the end of the file after 'endsolid', found " + show(t.text));
      }
      ++solids;
      const int solid_line = t.line;
      skip_rest_of_line();  // the solid's name
      for (;;) {
        const Token f = next();
        if (f.eof)
          fail(f, fmt::format("the file ends inside the solid that begins at line {} (truncated file?); "
                              "expected 'facet' or 'endsolid'",
                              solid_line));
        if (iequals(f.text, "endsolid")) {
          skip_rest_of_line();
          break;
        }
        if (!iequals(f.text, "facet"))
          fail(f, "expected 'facet' or 'endsolid', found " + show(f.text));
        tris.push_back(parse_facet(f));
      }
    }
    if (solids == 0) fail(Token{{}, line_, col_, true}, "the file holds no 'solid'; an ASCII STL begins with 'solid name'");
    return tris;
  }

 private:
  struct Token {
    std::string_view text;
    int line = 0, column = 0;
    bool eof = false;
  };

  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    throw InputError({path_, t.line, t.column, ""}, message);
  }

  Token next() {
    while (pos_ < data_.size() && is_space(data_[pos_])) advance();
    if (pos_ >= data_.size()) return {{}, line_, col_, true};
    Token t{{}, line_, col_, false};
    const std::size_t b = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) advance();
    t.text = data_.substr(b, pos_ - b);
    return t;
  }

  void skip_rest_of_line() {
    while (pos_ < data_.size() && data_[pos_] != '\n') advance();
  }

  void advance() {
    if (data_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }

  void expect(std::string_view keyword, std::string_view after, int facet_line) {
    const Token t = next();
    if (t.eof) truncated(t, facet_line, "'" + std::string(keyword) + "'");
    if (!iequals(t.text, keyword))
      fail(t, fmt::format("expected '{}' after '{}', found {}; a facet reads 'facet normal nx ny nz', "
                          "'outer loop', three 'vertex x y z', 'endloop', 'endfacet'",
                          keyword, after, show(t.text)));
  }

  // `expected`: what should come next, quoted if a keyword.
  [[noreturn]] void truncated(const Token& t, int facet_line, const std::string& expected) const {
    fail(t, fmt::format("the file ends inside the facet that begins at line {} (truncated file?); expected {}",
                        facet_line, expected));
  }

  // One number. `what` names it for the message ("x coordinate of vertex 2").
  double number(const std::string& what, int facet_line, bool need_finite) {
    const Token t = next();
    if (t.eof) truncated(t, facet_line, "a number (" + what + ")");
    std::string_view s = t.text;
    if (s.size() > 1 && s[0] == '+') s.remove_prefix(1);  // from_chars takes no '+'
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    const bool whole = end == s.data() + s.size();
    if (ec == std::errc::result_out_of_range && whole) {
      // Underflow (1e-400) reads as a tiny number; overflow (1e400) is infinite.
      v = std::strtod(std::string(s).c_str(), nullptr);
      if (std::isfinite(v)) return v;
      if (need_finite)
        fail(t, fmt::format("the {} is {}, beyond the range of a floating-point number; coordinates must be "
                            "finite numbers",
                            what, show(t.text)));
      return 0;
    }
    if (ec != std::errc() || !whole)
      fail(t, fmt::format("expected a number for the {}, found {}; a vertex line reads 'vertex x y z' with "
                          "three numbers such as 1.5 or -2.0e-3",
                          what, show(t.text)));
    if (need_finite && !std::isfinite(v))
      fail(t, fmt::format("the {} is {} (not a finite number); coordinates must be finite numbers", what,
                          show(t.text)));
    return v;
  }

  RawTriangle parse_facet(const Token& facet) {
    const int fl = facet.line;
    expect("normal", "facet", fl);
    // The stored normal is read for syntax but not used (normals are
    // recomputed from the vertex order), so a NaN normal is harmless.
    for (const char* c : {"x", "y", "z"}) number(std::string(c) + " component of the facet normal", fl, false);
    expect("outer", "facet normal", fl);
    expect("loop", "outer", fl);
    RawTriangle tri;
    tri.line = fl;
    int count = 0;
    for (;;) {
      const Token t = next();
      if (t.eof) truncated(t, fl, count < 3 ? "'vertex'" : "'endloop'");
      if (iequals(t.text, "endloop")) {
        if (count != 3)
          fail(t, fmt::format("the facet that begins at line {} has {} vertex line{}; a facet has exactly 3 "
                              "'vertex x y z' lines between 'outer loop' and 'endloop'",
                              fl, count, count == 1 ? "" : "s"));
        break;
      }
      if (iequals(t.text, "vertex")) {
        ++count;
        if (count > 3)
          fail(t, fmt::format("the facet that begins at line {} has more than 3 vertex lines; a facet has "
                              "exactly 3 'vertex x y z' lines between 'outer loop' and 'endloop'",
                              fl));
        Vec3& v = tri.v[count - 1];
        for (int c = 0; c < 3; ++c)
          v[c] = number(fmt::format("{} coordinate of vertex {}", "xyz"[c], count), fl, true);
        continue;
      }
      if (iequals(t.text, "endfacet") || iequals(t.text, "facet") || iequals(t.text, "endsolid") ||
          iequals(t.text, "solid"))
        fail(t, fmt::format("missing 'endloop' in the facet that begins at line {}: found {}; after the 3 vertex "
                            "lines comes 'endloop', then 'endfacet'",
                            fl, show(t.text)));
      fail(t, fmt::format("expected 'vertex' or 'endloop' in the facet that begins at line {}, found {}", fl,
                          show(t.text)));
    }
    const Token e = next();
    if (e.eof) truncated(e, fl, "'endfacet'");
    if (!iequals(e.text, "endfacet"))
      fail(e, fmt::format("missing 'endfacet' after 'endloop' in the facet that begins at line {}: found {}", fl,
                          show(e.text)));
    return tri;
  }

  const std::string& path_;
  std::string_view data_;
  std::size_t pos_ = 0;
  int line_ = 1, col_ = 1;
};

// --------------------------------------------------------------- binary ---

std::string triangle_key(std::uint64_t number) { return "triangle " + std::to_string(number); }

[[noreturn]] void binary_size_error(const std::string& path, std::string_view data) {
  const std::size_t size = data.size();
  const bool solid = begins_with_solid(data);
  const bool text = looks_textual(data.substr(0, 4096));
  if (size < kPreambleBytes)
    throw InputError({path, 0, 0, ""},
                     fmt::format("truncated or not an STL file: {} bytes; a binary STL has an 80-byte header and a "
                                 "4-byte triangle count (84 bytes) before 50 bytes per triangle, and an ASCII STL "
                                 "begins with 'solid'",
                                 size));
  const std::uint64_t n = le32(data.data() + kHeaderBytes);
  const std::uint64_t expected = kPreambleBytes + kRecordBytes * n;
  const std::uint64_t whole = (size - kPreambleBytes) / kRecordBytes;
  const std::uint64_t rest = (size - kPreambleBytes) % kRecordBytes;
  if (text && !solid)
    throw InputError({path, 0, 0, ""},
                     fmt::format("not an STL file: it looks like text but does not begin with 'solid' (as an "
                                 "ASCII STL must), and its size, {} bytes, is not 84 + 50 n for the n = {} "
                                 "triangles that bytes 80-83 would declare in a binary STL",
                                 size, n));
  const std::string hint =
      solid ? " (the file begins with 'solid' but holds bytes that never occur in text, so it was read as binary)"
            : "";
  if (size < expected)
    throw InputError({path, 0, 0, triangle_key(whole + 1)},
                     fmt::format("truncated binary STL: the header declares {} triangle{}, which take 84 + 50 x {} = "
                                 "{} bytes, but the file has {} bytes; triangle {} is {}{}",
                                 n, n == 1 ? "" : "s", n, expected, size, whole + 1, rest ? "incomplete" : "missing",
                                 hint));
  throw InputError({path, 0, 0, triangle_key(n + 1)},
                   fmt::format("binary STL triangle count mismatch: the header declares {} triangle{} (84 + 50 x {} "
                               "= {} bytes) but the file has {} bytes, room for {} triangles{}; the count in "
                               "bytes 80-83 must equal the number of 50-byte triangle records{}",
                               n, n == 1 ? "" : "s", n, expected, size, whole, rest ? fmt::format(" and {} bytes", rest) : "",
                               hint));
}

std::vector<RawTriangle> parse_binary(const std::string& path, std::string_view data, std::uint32_t n) {
  std::vector<RawTriangle> tris(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const char* rec = data.data() + kPreambleBytes + kRecordBytes * std::size_t(k);
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) {
        const float f = le_float(rec + 12 + 12 * i + 4 * c);
        if (!std::isfinite(f))
          throw InputError({path, 0, 0, triangle_key(k + 1ull)},
                           fmt::format("triangle {}: the {} coordinate of vertex {} is {}; coordinates must be "
                                       "finite numbers",
                                       k + 1ull, "xyz"[c], i + 1, std::isnan(f) ? "NaN" : "infinite"));
        tris[k].v[i][c] = f;
      }
  }
  return tris;
}

// ---------------------------------------------------------------- common ---

double bbox_diagonal(const std::vector<Vec3>& pts) {
  if (pts.empty()) return 0;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  return norm(hi - lo);
}

std::string list_triangles(const std::vector<std::size_t>& which, const std::vector<RawTriangle>& tris) {
  std::string s;
  for (std::size_t k = 0; k < which.size() && k < kListed; ++k) {
    if (k) s += ", ";
    s += std::to_string(which[k] + 1);
    if (tris[which[k]].line > 0) s += fmt::format(" (line {})", tris[which[k]].line);
  }
  if (which.size() > kListed) s += fmt::format(" and {} more", which.size() - kListed);
  return s;
}

struct Rotation {
  Vec3 k{0, 0, 1};
  double c = 1, s = 0;
  Vec3 apply(const Vec3& v) const { return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c)); }
};

Rotation make_rotation(const std::string& path, const StlTransform& t) {
  auto bad = [&](const std::string& m) { throw InputError({path, 0, 0, ""}, "STL transform: " + m); };
  if (!std::isfinite(t.scale) || !(t.scale > 0))
    bad(fmt::format("scale must be a positive finite number (0.001 for a file in millimetres), got {}", t.scale));
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(t.translate[c])) bad("translate must have three finite components");
  if (!std::isfinite(t.rotate_degrees)) bad("rotate_degrees must be a finite number");
  Rotation r;
  double deg = std::fmod(t.rotate_degrees, 360.0);
  if (deg < 0) deg += 360.0;
  if (deg == 0) return r;
  const Vec3 axis = t.rotate_axis;
  const double len = norm(axis);
  if (!std::isfinite(len) || !(len > 0)) bad("rotate_axis must be a finite, non-zero vector");
  r.k = axis / len;
  // Exact values for quarter turns, so that a 90-degree rotation of integer
  // coordinates gives integer coordinates.
  if (deg == 90) {
    r.c = 0, r.s = 1;
  } else if (deg == 180) {
    r.c = -1, r.s = 0;
  } else if (deg == 270) {
    r.c = 0, r.s = -1;
  } else {
    const double a = deg * std::numbers::pi / 180.0;
    r.c = std::cos(a), r.s = std::sin(a);
  }
  return r;
}

}  // namespace

StlReadResult read_stl(const std::string& path, const StlTransform& t, double weld_tolerance) {
  const Rotation rot = make_rotation(path, t);
  const std::string data = read_whole(path);
  if (data.empty())
    throw InputError({path, 0, 0, ""},
                     "empty file; an STL file is either text beginning with 'solid' or binary (80-byte header, "
                     "triangle count, 50 bytes per triangle)");

  // Binary or ASCII: decide by size first, because binary headers often begin
  // with "solid" too.
  std::vector<RawTriangle> raw;
  bool binary = false;
  if (data.size() >= kPreambleBytes) {
    const std::uint32_t n = le32(data.data() + kHeaderBytes);
    if (kPreambleBytes + kRecordBytes * std::uint64_t(n) == data.size()) {
      binary = true;
      raw = parse_binary(path, data, n);
    }
  }
  if (!binary) {
    if (!begins_with_solid(data) || !looks_textual(data)) binary_size_error(path, data);
    raw = AsciiParser(path, data).parse();
  }

  StlReadResult result;
  if (raw.empty()) {
    result.warnings.push_back("the STL file holds no triangles");
    return result;
  }

  // Degenerate triangles, judged on the file's own coordinates.
  std::vector<Vec3> pts;
  pts.reserve(3 * raw.size());
  for (const auto& r : raw) pts.insert(pts.end(), r.v.begin(), r.v.end());
  const double diag = bbox_diagonal(pts);
  const double area_floor = kRelativeAreaFloor * diag * diag;
  std::vector<std::size_t> kept, degenerate;
  kept.reserve(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const auto& v = raw[k].v;
    const bool repeated = v[0] == v[1] || v[1] == v[2] || v[2] == v[0];
    const double area = 0.5 * norm(cross(v[1] - v[0], v[2] - v[0]));
    if (repeated || area == 0 || area < area_floor)
      degenerate.push_back(k);
    else
      kept.push_back(k);
  }
  if (!degenerate.empty())
    result.warnings.push_back(fmt::format(
        "dropped {} degenerate triangle{} (repeated vertices or zero area, below 1e-12 x the squared "
        "bounding-box diagonal): triangle {}",
        degenerate.size(), degenerate.size() == 1 ? "" : "s", list_triangles(degenerate, raw)));

  // Transform, x' = R (scale x) + translate.
  pts.clear();
  for (const std::size_t k : kept)
    for (const Vec3& v : raw[k].v) pts.push_back(rot.apply(v * t.scale) + t.translate);

  // Weld.
  const double tol = weld_tolerance >= 0 ? weld_tolerance : kRelativeWeld * bbox_diagonal(pts);
  std::vector<Vec3> merged;
  const std::vector<std::int32_t> map = weld_vertex_map(pts, tol, merged);
  std::vector<std::size_t> collapsed;
  std::vector<std::int32_t> renumber(merged.size(), -1);
  TriangleMesh& mesh = result.mesh;
  mesh.triangles.reserve(kept.size());
  for (std::size_t j = 0; j < kept.size(); ++j) {
    const std::array<std::int32_t, 3> w{map[3 * j], map[3 * j + 1], map[3 * j + 2]};
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) {
      collapsed.push_back(kept[j]);
      continue;
    }
    std::array<std::int32_t, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      if (renumber[w[c]] < 0) {  // only vertices of kept triangles, in order of first use
        renumber[w[c]] = static_cast<std::int32_t>(mesh.vertices.size());
        mesh.vertices.push_back(merged[w[c]]);
      }
      tri[c] = renumber[w[c]];
    }
    mesh.triangles.push_back(tri);
  }
  if (!collapsed.empty())
    result.warnings.push_back(fmt::format(
        "dropped {} triangle{} whose vertices merged when vertices closer than {:g} m were welded: triangle {}",
        collapsed.size(), collapsed.size() == 1 ? "" : "s", tol, list_triangles(collapsed, raw)));
  result.dropped_degenerate = degenerate.size() + collapsed.size();
  if (mesh.triangles.empty()) result.warnings.push_back("no triangles are left after dropping degenerate ones");
  return result;
}

void write_stl(const std::string& path, const TriangleMesh& mesh, bool binary, const std::string& name) {
  const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k)
    for (const std::int32_t i : mesh.triangles[k])
      if (i < 0 || i >= nv)
        throw RunError(fmt::format("write_stl '{}': triangle {} refers to vertex {} but the mesh has {} vertices",
                                   path, k + 1, i, nv));
  constexpr double fmax = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double x = mesh.vertices[i][c];
      if (!std::isfinite(x) || (binary && std::fabs(x) > fmax))
        throw RunError(fmt::format("write_stl '{}': vertex {} has {} coordinate {}, which {}", path, i, "xyz"[c], x,
                                   std::isfinite(x) ? "does not fit a binary STL's 32-bit float"
                                                    : "is not a finite number"));
    }
  if (binary && mesh.triangles.size() > std::numeric_limits<std::uint32_t>::max())
    throw RunError(fmt::format("write_stl '{}': {} triangles exceed the binary STL's 32-bit count", path,
                               mesh.triangles.size()));

  // One line of text: no line breaks or other control characters in the name.
  std::string clean = name;
  for (char& ch : clean)
    if (static_cast<unsigned char>(ch) < 32 || ch == 127) ch = ' ';

  auto normal_of = [&](const std::array<std::int32_t, 3>& t) {
    const Vec3& a = mesh.vertices[t[0]];
    return normalized(cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a));
  };

  write_atomically(path, [&](std::ostream& out) {
    std::string buf;
    constexpr std::size_t kFlush = 1 << 20;
    if (binary) {
      std::string header = "binary STL written by demix: " + clean;  // never begins with "solid"
      header.resize(kHeaderBytes, '\0');
      buf += header;
      put_le32(buf, static_cast<std::uint32_t>(mesh.triangles.size()));
      for (const auto& t : mesh.triangles) {
        const Vec3 n = normal_of(t);
        for (int c = 0; c < 3; ++c) put_le_float(buf, static_cast<float>(n[c]));
        for (const std::int32_t i : t)
          for (int c = 0; c < 3; ++c) put_le_float(buf, static_cast<float>(mesh.vertices[i][c]));
        buf.append(2, '\0');  // attribute byte count: zero, as the specification asks
        if (buf.size() >= kFlush) out.write(buf.data(), std::streamsize(buf.size())), buf.clear();
      }
    } else {
      auto it = std::back_inserter(buf);
      fmt::format_to(it, "solid {}\n", clean);
      for (const auto& t : mesh.triangles) {
        const Vec3 n = normal_of(t);
        fmt::format_to(it, "  facet normal {} {} {}\n    outer loop\n", n.x, n.y, n.z);
        for (const std::int32_t i : t) {
          const Vec3& v = mesh.vertices[i];
          fmt::format_to(it, "      vertex {} {} {}\n", v.x, v.y, v.z);
        }
        fmt::format_to(it, "    endloop\n  endfacet\n");
        if (buf.size() >= kFlush) out.write(buf.data(), std::streamsize(buf.size())), buf.clear();
      }
      fmt::format_to(it, "endsolid {}\n", clean);
    }
    out.write(buf.data(), std::streamsize(buf.size()));
  });
}

}  // namespace demix
