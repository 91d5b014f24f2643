#pragma once
// Shared by the scenario tests: minimal scenario texts and the checks that an
// InputError names the file, line, column and key.
#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "scenario/scenario.hpp"

namespace demix {
namespace {

constexpr const char* kFile = "test.toml";
constexpr double kPi = std::numbers::pi;

// 1-based line and column of a place in the text.
struct Loc {
  int line = 0;
  int column = 0;
};

// Where `needle` starts (its `nth` occurrence), plus `shift` characters.
Loc find_loc(const std::string& text, const std::string& needle, std::size_t shift = 0, int nth = 0) {
  std::size_t pos = text.find(needle);
  for (int k = 0; k < nth && pos != std::string::npos; ++k) pos = text.find(needle, pos + 1);
  if (pos == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << needle << "' is not in the scenario text";
    return {};
  }
  pos += shift;
  Loc loc{1, 1};
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

// Where the value after "key = " starts (the needle includes "= ").
Loc value_loc(const std::string& text, const std::string& needle, int nth = 0) {
  return find_loc(text, needle, needle.size(), nth);
}

// A small valid scenario assembled from parts, so that each test changes only
// the part it is about.
struct Doc {
  std::string top;  // top-level keys (before any table)
  std::string simulation = "time_step = 1e-5\n";
  std::string species =
      "[[species]]\n"
      "name = \"glass\"\n"
      "density = 2500.0\n"
      "youngs_modulus = 1e7\n"
      "poisson_ratio = 0.25\n";
  std::string contact;
  std::string walls;
  std::string stages =
      "[[stage]]\n"
      "name = \"settle\"\n"
      "end = { steps = 10 }\n";

  std::string str() const {
    return top + "[simulation]\n" + simulation + "\n" + species + "\n" + contact + "\n" + walls + "\n" + stages;
  }
};

const std::string kFloor =
    "[[wall]]\n"
    "name = \"floor\"\n"
    "species = \"glass\"\n"
    "type = \"plane\"\n"
    "point = [0.0, 0.0, 0.0]\n"
    "normal = [0.0, 0.0, 1.0]\n";

const std::string kInsertHead =
    "[[stage]]\n"
    "name = \"fill\"\n"
    "end = { steps = 10 }\n"
    "[[stage.insert]]\n"
    "region = { box = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.1] } }\n"
    "count = 10\n"
    "[[stage.insert.component]]\n"
    "species = \"glass\"\n";

std::optional<InputError> parse_error(const std::string& text) {
  try {
    parse_scenario(text, kFile);
  } catch (const InputError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected an InputError, got another exception: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "expected an InputError, but the scenario parsed:\n" << text;
  return std::nullopt;
}

// The error names the file, the expected line:column and key, what() holds
// "test.toml:line:col", and the message holds `message_part`.
void check_error(const std::string& text, const std::string& key, Loc loc, const std::string& message_part) {
  const std::optional<InputError> e = parse_error(text);
  if (!e) return;
  const SourcePlace& p = e->place();
  const std::string what = e->what();
  EXPECT_EQ(p.file, kFile) << what;
  EXPECT_EQ(p.key, key) << what;
  EXPECT_EQ(p.line, loc.line) << what;
  EXPECT_EQ(p.column, loc.column) << what;
  EXPECT_GT(p.line, 0) << what;
  EXPECT_GT(p.column, 0) << what;
  const std::string where = std::string(kFile) + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
  EXPECT_NE(what.find(where), std::string::npos) << "what() = " << what << "\nexpected to contain " << where;
  if (!key.empty()) EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
  EXPECT_NE(what.find(message_part), std::string::npos) << "what() = " << what << "\nexpected to contain '"
                                                         << message_part << "'";
}

#define EXPECT_INPUT_ERROR(text, key, loc, message_part) \
  do {                                                    \
    SCOPED_TRACE(text);                                   \
    check_error((text), (key), (loc), (message_part));    \
  } while (0)

// ---------------------------------------------------------------------------
// Valid files

}  // namespace
}  // namespace demix
