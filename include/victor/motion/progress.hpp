// Progress rules of the Motion Progress Evaluator (§4.3, eq. for progress): how S(p, l^motion) becomes
// MotionEstimate::progress, the fraction of the motion done that the potential multiplies by lambda_m.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/error.hpp"
#include "victor/observation.hpp"

namespace victor {

// The well-posed reading (DESIGN ambiguity 2): clamp(1 + S/lambda_m, 0, 1), i.e. (lambda_m + S)/lambda_m, so
// lambda_m·progress = clamp(lambda_m + S, 0, lambda_m): 1 at the text embedding, falling with distance.
struct WellPosedProgress {
  float lambda_m = 36;
  float operator()(float s) const { return std::clamp(1.0f + s / lambda_m, 0.0f, 1.0f); }
};

// The paper as written: progress = S(p, l^motion), here divided by lambda_m to be a fraction; <= 0 under -L2.
struct PaperProgress {
  float lambda_m = 36;
  float operator()(float s) const { return s / lambda_m; }
};

// A trained MPE's mean distance -S(p, l^b) at the first and last frames of each motion b's videos, and how many
// videos were measured (measure_progress_range in victor/motion/lambda_m.hpp; 0 videos: start and end are NaN).
struct ProgressRange {
  std::vector<double> start, end;
  std::vector<int> videos;
};

// Whether motion b's range can be read: measured on videos, its mean start a finite distance above its mean end
// (a motion the model brings nearer its text), and that end a distance, never below 0.
inline bool well_posed(const ProgressRange& r, std::size_t b) {
  return r.videos[b] > 0 && std::isfinite(r.start[b]) && std::isfinite(r.end[b]) && r.start[b] > r.end[b] &&
         r.end[b] >= 0;
}

// Throws victor::shape_error, naming `who`, unless the range has one start, end and video count per motion and
// every motion was measured on videos, its mean start a finite distance above its mean end (a motion the model
// brings nearer its text). With `names` (the schema's motions, by MotionId), the message names the motion too.
inline void check_progress_range(const ProgressRange& r, const std::string& who,
                                 std::span<const std::string> names = {}) {
  if (r.end.size() != r.start.size() || r.videos.size() != r.start.size())
    throw shape_error(who + ": " + std::to_string(r.start.size()) + " starts, " + std::to_string(r.end.size()) +
                      " ends and " + std::to_string(r.videos.size()) +
                      " video counts, expected one of each per motion");
  const auto motion = [&](std::size_t b) {
    return "motion " + std::to_string(b) + (b < names.size() ? " (\"" + names[b] + "\")" : "");
  };
  for (std::size_t b = 0; b < r.start.size(); ++b) {
    if (r.videos[b] <= 0) throw shape_error(who + ": " + motion(b) + " has no video its range was measured on");
    if (!well_posed(r, b))
      throw shape_error(who + ": " + motion(b) + " starts at distance " + std::to_string(r.start[b]) +
                        " and ends at " + std::to_string(r.end[b]) +
                        ", expected finite distances >= 0 with the start above the end");
  }
}

// Beyond the paper: each motion's progress on its own measured range. A trained MPE rarely brings p onto l^b: a
// motion's videos may begin 24 units from l^b and end 14 away, so WellPosedProgress reads it from 0.09 to 0.48 and
// a motion with a short range barely moves the potential (issue 5's notes). Here distance start_b reads 0 and
// end_b reads `at_end`, linearly; nearer than end_b progress keeps rising, linearly to 1 at distance 0, so the
// last stretch of a motion still pays and its end stays below the next motion's start. at_end = 1 reads every
// frame nearer than end_b as done. The evaluator passes the schema's MotionId of motion*.
class CalibratedProgress {
 public:
  CalibratedProgress() = default;
  // Throws victor::shape_error for a motion without videos, or whose mean start is not a finite distance
  // above its mean end (a motion the model does not bring nearer its text), and for at_end outside (0, 1].
  explicit CalibratedProgress(const ProgressRange& r, float at_end = 1) : at_end_(at_end) {
    if (!(at_end > 0 && at_end <= 1))
      throw shape_error("CalibratedProgress: at_end is " + std::to_string(at_end) + ", expected a value in (0, 1]");
    check_progress_range(r, "CalibratedProgress");
    for (std::size_t b = 0; b < r.start.size(); ++b) {
      start_.push_back(float(r.start[b]));
      end_.push_back(float(r.end[b]));
    }
  }

  std::size_t motions() const { return start_.size(); }
  float at_end() const { return at_end_; }

  float operator()(float s, MotionId b) const {
    if (b < 0 || std::size_t(b) >= start_.size())
      throw shape_error("CalibratedProgress: motion " + std::to_string(b) + " is outside the " +
                        std::to_string(start_.size()) + " calibrated motions");
    const float start = start_[std::size_t(b)], end = end_[std::size_t(b)], d = -s;
    if (d >= end) return std::max(0.0f, at_end_ * (start - d) / (start - end));
    return end > 0 ? std::min(1.0f, at_end_ + (1 - at_end_) * (end - d) / end) : 1.0f;
  }

 private:
  std::vector<float> start_, end_;
  float at_end_ = 1;
};

// A progress rule that reads which motion the similarity is to (CalibratedProgress) rather than S alone.
template <class P>
concept MotionAwareProgress = requires(const P& p, float s, MotionId b) {
  { p(s, b) } -> std::convertible_to<float>;
};

// Progress by rule `p` of similarity `s` to motion `b`: rules that read S alone are not told the motion.
template <class P>
float read_progress(const P& p, float s, MotionId b) {
  if constexpr (MotionAwareProgress<P>) return float(p(s, b));
  else return float(p(s));
}

// Beyond the paper: the motions marked in `chosen` read through one rule and every other motion through another,
// e.g. CalibratedProgress only where it helps and WellPosedProgress elsewhere: calibrating every motion raised
// "pick the blue block" but lowered "open the box" and "open the drawer" (issue 5's notes).
template <class Chosen, class Others>
class SelectedProgress {
 public:
  SelectedProgress(Chosen chosen, Others others, std::vector<bool> is_chosen)
      : chosen_(std::move(chosen)), others_(std::move(others)), is_chosen_(std::move(is_chosen)) {}

  float operator()(float s, MotionId b) const {
    if (b < 0 || std::size_t(b) >= is_chosen_.size())
      throw shape_error("SelectedProgress: motion " + std::to_string(b) + " is outside the " +
                        std::to_string(is_chosen_.size()) + " motions it selects among");
    return is_chosen_[std::size_t(b)] ? read_progress(chosen_, s, b) : read_progress(others_, s, b);
  }

 private:
  Chosen chosen_;
  Others others_;
  std::vector<bool> is_chosen_;
};

}  // namespace victor
