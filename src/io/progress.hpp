#pragma once
// The progress line of a long run, on stderr: stage, step, simulated time,
// speed and ETA. On a terminal it redraws one line about once a second;
// otherwise (a log file, CI) it prints a full line every ten seconds.
#include <chrono>
#include <string>

namespace demix {

class Progress {
 public:
  explicit Progress(bool enabled);
  // `fraction` in [0, 1] of the stage done, or < 0 when unknown.
  void update(const std::string& stage, int stage_index, int stage_count, long long step, double time,
              double fraction, double steps_per_second, double particle_steps_per_second);
  void finish_line();

 private:
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point last_;
  std::chrono::steady_clock::time_point stage_start_;
  std::string stage_;
  bool dirty_ = false;
};

std::string format_duration(double seconds);

}  // namespace demix
