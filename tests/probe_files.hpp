#pragma once
// Shared by the probe tests: a file's bytes, and a fresh scratch folder.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace demix::testing {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An empty folder under the temporary directory, named after the test.
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / (prefix + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace demix::testing
