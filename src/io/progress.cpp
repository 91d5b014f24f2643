#include "io/progress.hpp"

#include <unistd.h>

#include <cstdio>

#include "fmt/format.h"

namespace demix {

Progress::Progress(bool enabled)
    : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0), last_(std::chrono::steady_clock::now()) {}

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e8) return "?";
  const long long t = static_cast<long long>(s + 0.5);
  return fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
}

void Progress::update(const std::string& stage, int stage_index, int stage_count, long long step, double time,
                      double fraction, double sps, double psps) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (stage != stage_) {
    stage_ = stage;
    stage_start_ = now;
  }
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 1.0 : 10.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : -1;
  const std::string line =
      fmt::format("[stage {}/{} {}] step {}  t = {:.5g} s  {:.3g} steps/s  {:.3g} particle-steps/s  {}  ETA {}",
                  stage_index + 1, stage_count, stage, step, time, sps, psps,
                  fraction >= 0 ? fmt::format("{:.0f}%", 100 * fraction) : std::string("--"), format_duration(eta));
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    dirty_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish_line() {
  if (dirty_) std::fprintf(stderr, "\n");
  dirty_ = false;
}

}  // namespace demix
