// libFuzzer target: arbitrary bytes as a scenario file.
//
// parse_scenario must either return a validated Scenario or throw InputError
// (a mistake in the file, with file:line:column) or RunError. Anything else is
// a finding: a crash, a sanitizer report, a hang, or another exception type
// (reported here with its type and message, then abort()).
//
// [initial] csv = "..." makes the parser stat() that path relative to the
// working directory; nothing is opened or written.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "core/error.hpp"
#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const demix::Scenario s = demix::parse_scenario(text, "fuzz.toml");
    (void)demix::smallest_radius(s);
  } catch (const demix::InputError&) {
  } catch (const demix::RunError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scenario_fuzz: unexpected exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "scenario_fuzz: unexpected exception of a non-std type\n");
    std::abort();
  }
  return 0;
}
