// libFuzzer target: arbitrary bytes as an initial-state particle CSV file.
//
// read_particles_csv reads from a path: each input goes to an in-memory file
// (memfd_input.hpp). The input is read into a fresh Simulation with one
// species and the type map {1 -> 0, 2 -> 0}. InputError and RunError are
// expected outcomes; anything else is a finding (crash, sanitizer report,
// hang, or another exception type: reported with its type and message, then
// abort()).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <typeinfo>

#include "core/error.hpp"
#include "io/csv_state.hpp"
#include "memfd_input.hpp"
#include "sim/simulation.hpp"

namespace {
std::unique_ptr<MemfdInput> g_input;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_input = std::make_unique<MemfdInput>("demix_csv_fuzz");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = g_input->write(data, size);
  demix::Simulation sim;
  sim.materials().add_species({"glass", 2500.0, 1e7, 0.25});
  sim.materials().finalize();
  const std::map<std::int64_t, int> types{{1, 0}, {2, 0}};
  try {
    (void)demix::read_particles_csv(path, types, sim);
  } catch (const demix::InputError&) {
  } catch (const demix::RunError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "csv_fuzz: unexpected exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "csv_fuzz: unexpected exception of a non-std type\n");
    std::abort();
  }
  return 0;
}
