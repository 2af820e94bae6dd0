// A one-line training progress bar on stderr (step, named values, steps/s, ETA), silent when stderr is
// not a terminal so logs and test output stay clean.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace victor::nn {

class ProgressBar {
 public:
  explicit ProgressBar(long total, std::string label = "train", bool enabled = ::isatty(STDERR_FILENO) != 0)
      : total_(total), label_(std::move(label)), enabled_(enabled), start_(clock::now()), last_(start_) {}

  // Redraws at most ten times a second, and always at the last step.
  void update(long step, const std::vector<std::pair<std::string, double>>& values) {
    if (!enabled_) return;
    const auto now = clock::now();
    if (step < total_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? double(step - first_) / elapsed : 0;
    std::string line = "\r" + label_ + " " + std::to_string(step) + "/" + std::to_string(total_);
    char buf[64];
    for (const auto& [name, v] : values) {
      std::snprintf(buf, sizeof buf, " %s %.4f", name.c_str(), v);
      line += buf;
    }
    const double eta = rate > 0 ? double(total_ - step) / rate : 0;
    std::snprintf(buf, sizeof buf, " | %.1f steps/s ETA %dm%02ds ", rate, int(eta) / 60, int(eta) % 60);
    line += buf;
    std::fputs(line.c_str(), stderr);
    if (step >= total_) std::fputs("\n", stderr);
    std::fflush(stderr);
  }
  // Steps already done before this bar started (a resumed run), so the rate counts only new ones.
  void resume_from(long step) { first_ = step; }

 private:
  using clock = std::chrono::steady_clock;
  long total_;
  long first_ = 0;
  std::string label_;
  bool enabled_;
  clock::time_point start_, last_;
};

}  // namespace victor::nn
