#include "profile/compare.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

namespace vge::profile {

namespace {

std::vector<Speedup> match(const std::vector<OpStats>& current, int current_runs, const std::vector<OpStats>& baseline,
                           int baseline_runs) {
  std::map<std::pair<std::string, std::string>, Speedup> rows;
  for (const auto& s : baseline) {
    auto& r = rows[{s.op, s.shape}];
    r.op = s.op;
    r.shape = s.shape;
    r.baseline_us += s.total_us / baseline_runs;
  }
  for (const auto& s : current) {
    auto& r = rows[{s.op, s.shape}];
    r.op = s.op;
    r.shape = s.shape;
    r.current_us += s.total_us / current_runs;
  }
  std::vector<Speedup> out;
  for (auto& [key, r] : rows) out.push_back(r);
  // The baseline's heaviest first; ops only in this profile after them, by their own time.
  std::sort(out.begin(), out.end(), [](const Speedup& a, const Speedup& b) {
    if (a.baseline_us != b.baseline_us) return a.baseline_us > b.baseline_us;
    return a.current_us > b.current_us;
  });
  return out;
}

nlohmann::json row_json(const Speedup& s) {
  nlohmann::json j{{"op", s.op}, {"baseline_us", s.baseline_us}, {"current_us", s.current_us}, {"speedup", s.speedup()}};
  if (!s.shape.empty()) j["shape"] = s.shape;
  return j;
}

}  // namespace

Comparison compare_profiles(const Profile& current, const Profile& baseline) {
  Comparison c;
  c.by_op = match(current.by_op, current.repeats, baseline.by_op, baseline.repeats);
  c.by_shape = match(current.ops, current.repeats, baseline.ops, baseline.repeats);
  c.total.op = "total";
  c.total.baseline_us = baseline.gpu_us_per_run();
  c.total.current_us = current.gpu_us_per_run();
  return c;
}

nlohmann::json to_json(const Comparison& c) {
  nlohmann::json by_op = nlohmann::json::array(), by_shape = nlohmann::json::array();
  for (const auto& s : c.by_op) by_op.push_back(row_json(s));
  for (const auto& s : c.by_shape) by_shape.push_back(row_json(s));
  return {{"total", row_json(c.total)}, {"by_op", by_op}, {"by_shape", by_shape}};
}

}  // namespace vge::profile
