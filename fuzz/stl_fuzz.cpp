// libFuzzer target: arbitrary bytes as an STL file (ASCII or binary).
//
// read_stl reads from a path: each input goes to an in-memory file
// (memfd_input.hpp). It is read with a scale and rotation, as scenario files
// place meshes, and the mesh it returns must be consistent: every triangle
// indexes existing vertices, every vertex is finite. InputError is the
// expected outcome for a broken file; anything else is a finding.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <typeinfo>

#include "core/error.hpp"
#include "io/stl.hpp"
#include "memfd_input.hpp"

namespace {
std::unique_ptr<MemfdInput> g_input;

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "stl_fuzz: %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_input = std::make_unique<MemfdInput>("demix_stl_fuzz");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = g_input->write(data, size);
  demix::StlTransform t;
  t.scale = 0.001;
  t.rotate_axis = {1, 1, 0};
  t.rotate_degrees = 30;
  try {
    const demix::StlReadResult r = demix::read_stl(path, t);
    for (const auto& v : r.mesh.vertices)
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) finding("a vertex is not finite");
    for (const auto& tri : r.mesh.triangles)
      for (int k : tri)
        if (k < 0 || static_cast<std::size_t>(k) >= r.mesh.vertices.size()) finding("a triangle indexes no vertex");
  } catch (const demix::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stl_fuzz: unexpected exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    finding("unexpected exception of a non-std type");
  }
  return 0;
}
