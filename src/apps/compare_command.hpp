#pragma once
// `demix compare`: the comparisons across runs of study 003.
//   correlation A.csv B.csv [--column SI] [--points 101]
//       Pearson's R of two series on normalised time (first column = time)
//   cohen --a x1 x2 ... --b y1 y2 ...      Cohen's d between two sets
//   alpha TABLE.csv [--run run] [--value mean_SI]
//       spread of run means over the mean spread of repetitions
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

struct CompareOptions {
  CLI::App* correlation = nullptr;
  CLI::App* cohen = nullptr;
  CLI::App* alpha = nullptr;
  std::string a_file, b_file, column = "SI", table, run_column = "run", value_column = "mean_SI";
  int points = 101;
  std::vector<double> a, b;
};

CLI::App* add_compare_command(CLI::App& app, CompareOptions& o);
int run_compare(const CompareOptions& o);
