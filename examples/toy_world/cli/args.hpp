// Option parsing for victor-toyworld subcommands: "--name value" options and "--flag" switches.
#pragma once

#include <charconv>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "victor/motion/mpe_model.hpp"
#include "victor/motion/trainer.hpp"

namespace victor::toyworld::cli {

// A command line that does not fit the command's usage (exit code 2).
class usage_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A number as a user would write it: 0.8, not std::to_string's 0.800000.
template <class T>
std::string number_text(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Args {
 public:
  // `options` take a value, `flags` do not; any other argument is refused.
  Args(const std::vector<std::string>& args, const std::vector<std::string_view>& options,
       const std::vector<std::string_view>& flags = {}) {
    const std::set<std::string_view> opt(options.begin(), options.end()), flg(flags.begin(), flags.end());
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (flg.count(a)) {
        flags_.insert(a);
      } else if (opt.count(a)) {
        if (i + 1 >= args.size()) throw usage_error("option " + a + " needs a value");
        if (values_.count(a)) throw usage_error("option " + a + " given twice");
        values_[a] = args[++i];
      } else {
        throw usage_error("unknown argument \"" + a + "\"");
      }
    }
  }

  bool flag(std::string_view name) const { return flags_.count(std::string(name)) > 0; }
  std::optional<std::string> get(std::string_view name) const {
    auto it = values_.find(std::string(name));
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  std::string required(std::string_view name) const {
    if (auto v = get(name)) return *v;
    throw usage_error("missing option " + std::string(name));
  }
  template <class T>
  T number(std::string_view name, T fallback, T lo, T hi) const {
    auto v = get(name);
    if (!v) return fallback;
    T out{};
    const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
    if (ec != std::errc() || end != v->data() + v->size() || out < lo || out > hi)
      throw usage_error("option " + std::string(name) + " expects a number in [" + number_text(lo) + ", " +
                        number_text(hi) + "], got \"" + *v + "\"");
    return out;
  }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

// The names of a comma-separated list ("a, b,c"), trimmed of spaces, empty items dropped.
inline std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// --advance-progress P, shared by the commands that read FilteredSelection::advance_bar: P in (0, 1], and only with
// --in-order-motions (`in_order`), whose step past the furthest motion the bar holds; absent: 0, no bar.
inline float advance_progress_option(const Args& a, bool in_order) {
  if (!a.get("--advance-progress")) return 0;
  if (!in_order) throw usage_error("--advance-progress P needs --in-order-motions");
  const float p = a.number("--advance-progress", 0.f, 0.f, 1.f);
  if (!(p > 0)) throw usage_error("--advance-progress expects P in (0, 1], got 0");
  return p;
}

// --lapse-progress L, for FilteredSelection::lapse_bar: L in (0, P), and only with --advance-progress P (`advance`);
// absent: 0, a bar that once met stays met.
inline float lapse_progress_option(const Args& a, float advance) {
  const auto given = a.get("--lapse-progress");
  if (!given) return 0;
  if (advance == 0) throw usage_error("--lapse-progress L needs --advance-progress P");
  const float lapse = a.number("--lapse-progress", 0.f, 0.f, advance);
  if (!(lapse > 0 && lapse < advance))
    throw usage_error("--lapse-progress expects L in (0, " + number_text(advance) + "), got " + *given);
  return lapse;
}

// --context-lag K and --motion-context-only, for the MPE's heads; `heads` holds the command's defaults. The switch
// keeps the progress head on the single frame (MpeHeadConfig::progress_context), so it needs a lag.
inline void motion_context_options(const Args& a, MpeHeadConfig& heads) {
  heads.context_lag = a.number<int>("--context-lag", heads.context_lag, 0, 1000);
  heads.progress_context = !a.flag("--motion-context-only");
  if (!heads.progress_context && heads.context_lag == 0)
    throw usage_error("--motion-context-only needs a motion context: --context-lag K with K > 0");
}

// --anchor W, and --anchor-to-go or --anchor-elapsed for its target, for the MPE's progress anchor
// (MpeLossWeights::anchor, MpeTrainConfig::anchor_to_go); `train` holds the command's defaults. A switch sets the
// anchor's target, so it needs a weight W > 0, and the two exclude each other.
inline void anchor_options(const Args& a, MpeTrainConfig& train) {
  train.weights.anchor = a.number<double>("--anchor", train.weights.anchor, 0, 1000);
  const bool to_go = a.flag("--anchor-to-go"), elapsed = a.flag("--anchor-elapsed");
  if (to_go && elapsed)
    throw usage_error("--anchor-to-go and --anchor-elapsed are two targets of the progress anchor; give one");
  if (!to_go && !elapsed) return;
  if (train.weights.anchor == 0)
    throw usage_error(std::string(to_go ? "--anchor-to-go" : "--anchor-elapsed") +
                      " sets the progress anchor's target; it needs --anchor W with W > 0");
  train.anchor_to_go = to_go;
}

}  // namespace victor::toyworld::cli
