#pragma once
// `--compare other.json`: per-op speed-ups between two profiles (before/after a shader
// change, fp32 vs int8 weights), on GPU time per run (totals / repeats, so profiles with
// different repetition counts compare).
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "profile/profile_data.h"

namespace vge::profile {

struct Speedup {
  std::string op, shape;
  double baseline_us = 0;  // per run; 0 when the baseline has no such dispatches
  double current_us = 0;   // per run; 0 when this profile has none
  // baseline / current: > 1 means this profile is faster. 0 when either side is missing.
  double speedup() const { return baseline_us > 0 && current_us > 0 ? baseline_us / current_us : 0; }
};

struct Comparison {
  Speedup total;                   // every dispatch
  std::vector<Speedup> by_op;      // sorted by the baseline's time, largest first
  std::vector<Speedup> by_shape;   // (op, shape) pairs, same order
};

Comparison compare_profiles(const Profile& current, const Profile& baseline);

nlohmann::json to_json(const Comparison& c);

}  // namespace vge::profile
