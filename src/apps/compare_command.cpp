#include "compare_command.hpp"

#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "measure/statistics.hpp"

namespace {

using demix::InputError;
using demix::SourcePlace;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

// The named columns of a CSV file with a header row, as strings.
std::vector<std::vector<std::string>> columns(const std::string& path, const std::vector<std::string>& names) {
  std::ifstream in(path);
  if (!in) throw InputError(SourcePlace{path, 0, 0, ""}, "cannot open the file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(SourcePlace{path, 1, 1, ""}, "the file is empty");
  const auto header = split(line);
  std::vector<std::size_t> at;
  for (const auto& n : names) {
    std::size_t k = 0;
    while (k < header.size() && header[k] != n) ++k;
    if (k == header.size())
      throw InputError(SourcePlace{path, 1, 1, n}, fmt::format("no column '{}'; the header is: {}", n, line));
    at.push_back(k);
  }
  std::vector<std::vector<std::string>> out(names.size());
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const auto cells = split(line);
    for (std::size_t c = 0; c < at.size(); ++c) {
      if (at[c] >= cells.size())
        throw InputError(SourcePlace{path, row, 1, names[c]}, fmt::format("the row has only {} cells", cells.size()));
      out[c].push_back(cells[at[c]]);
    }
  }
  return out;
}

double number(const std::string& path, int row, const std::string& column, const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw InputError(SourcePlace{path, row, 1, column}, fmt::format("'{}' is not a number", s));
}

std::pair<std::vector<double>, std::vector<double>> series(const std::string& path, const std::string& column) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  const std::string time = split(header).empty() ? std::string() : split(header)[0];
  const auto cols = columns(path, {time, column});
  std::vector<double> t, y;
  for (std::size_t k = 0; k < cols[0].size(); ++k) {
    t.push_back(number(path, static_cast<int>(k) + 2, time, cols[0][k]));
    y.push_back(number(path, static_cast<int>(k) + 2, column, cols[1][k]));
  }
  if (t.size() < 2) throw InputError(SourcePlace{path, 0, 0, column}, "needs two or more rows");
  return {t, y};
}

}  // namespace

CLI::App* add_compare_command(CLI::App& app, CompareOptions& o) {
  auto* c = app.add_subcommand("compare", "compare series and sets of runs (study 003)");
  c->require_subcommand(1);
  o.correlation = c->add_subcommand("correlation", "Pearson's R of two series on normalised time");
  o.correlation->add_option("a", o.a_file, "first CSV (first column: time)")->required();
  o.correlation->add_option("b", o.b_file, "second CSV")->required();
  o.correlation->add_option("--column", o.column, "column to compare (default SI)");
  o.correlation->add_option("--points", o.points, "points of normalised time (default 101)")->check(CLI::Range(2, 100000));
  o.cohen = c->add_subcommand("cohen", "Cohen's d between two sets of values");
  o.cohen->add_option("--a", o.a, "first set")->required()->expected(2, 1 << 20);
  o.cohen->add_option("--b", o.b, "second set")->required()->expected(2, 1 << 20);
  o.alpha = c->add_subcommand("alpha", "spread of run means over the mean spread of repetitions");
  o.alpha->add_option("table", o.table, "CSV with a run column and a value column")->required();
  o.alpha->add_option("--run", o.run_column, "column naming the run (default run)");
  o.alpha->add_option("--value", o.value_column, "column of values (default mean_SI)");
  return c;
}

int run_compare(const CompareOptions& o) {
  using namespace demix;
  if (*o.correlation) {
    const auto [ta, ya] = series(o.a_file, o.column);
    const auto [tb, yb] = series(o.b_file, o.column);
    const double r = pearson(resample_normalised(ta, ya, o.points), resample_normalised(tb, yb, o.points));
    fmt::print("R = {:.6f} ({} points of normalised time, column {})\n", r, o.points, o.column);
  } else if (*o.cohen) {
    fmt::print("d = {:.6f} (mean a {:.6g}, mean b {:.6g})\n", cohens_d(o.a, o.b), mean_of(o.a), mean_of(o.b));
  } else if (*o.alpha) {
    const auto cols = columns(o.table, {o.run_column, o.value_column});
    std::map<std::string, std::vector<double>> runs;
    for (std::size_t k = 0; k < cols[0].size(); ++k)
      runs[cols[0][k]].push_back(number(o.table, static_cast<int>(k) + 2, o.value_column, cols[1][k]));
    std::vector<std::vector<double>> v;
    for (auto& [name, values] : runs) v.push_back(values);
    fmt::print("alpha = {:.6f} over {} runs\n", repetition_alpha(v), v.size());
  }
  return 0;
}
