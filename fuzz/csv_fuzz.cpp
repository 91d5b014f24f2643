// libFuzzer target: arbitrary bytes as an initial-state particle CSV file.
//
// read_particles_csv reads from a path, so each input is written to an
// in-memory file (memfd_create) that the reader opens as /proc/self/fd/N:
// nothing is left on disk, even when an input crashes the process. The input
// is read into a fresh Simulation with one species and the type map
// {1 -> 0, 2 -> 0}. InputError and RunError are expected outcomes; anything
// else is a finding (crash, sanitizer report, hang, or another exception type:
// reported with its type and message, then abort()).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <typeinfo>

#include "core/error.hpp"
#include "io/csv_state.hpp"
#include "sim/simulation.hpp"

namespace {

int g_fd = -1;
std::string g_path;

[[noreturn]] void die(const char* what) {
  std::perror(what);
  std::abort();
}

void write_input(const std::uint8_t* data, std::size_t size) {
  if (::ftruncate(g_fd, 0) != 0) die("csv_fuzz: ftruncate");
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pwrite(g_fd, data + done, size - done, static_cast<off_t>(done));
    if (n <= 0) die("csv_fuzz: pwrite");
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_fd = ::memfd_create("demix_csv_fuzz", 0);
  if (g_fd < 0) die("csv_fuzz: memfd_create");
  g_path = "/proc/self/fd/" + std::to_string(g_fd);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  write_input(data, size);
  demix::Simulation sim;
  sim.materials().add_species({"glass", 2500.0, 1e7, 0.25});
  sim.materials().finalize();
  const std::map<std::int64_t, int> types{{1, 0}, {2, 0}};
  try {
    (void)demix::read_particles_csv(g_path, types, sim);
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
