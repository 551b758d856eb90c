#include "profile/profile_data.h"

#include <cmath>
#include <fstream>

#include "vggt_edge/error.h"

namespace vge::profile {

double Profile::gpu_us_per_run() const {
  double us = 0;
  for (const auto& s : by_op) us += s.total_us;
  return us / std::max(repeats, 1);
}

Profile summarize(const std::vector<DispatchRecord>& records, int repeats) {
  Profile p;
  p.repeats = std::max(repeats, 1);
  p.ops = aggregate_by_op_shape(records);
  p.by_op = aggregate_by_op(records);
  p.timing = check_timing(records);
  return p;
}

namespace {

// JSON numbers cannot be infinite: an intensity without bytes is written as null.
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json stats_json(const OpStats& s, const Roof& roof) {
  const RoofPlacement place = place_on_roof(s.flops, s.bytes, s.total_us / double(std::max<int64_t>(s.count, 1)), roof);
  nlohmann::json j{{"op", s.op}, {"count", s.count}, {"total_us", s.total_us}, {"median_us", s.median_us},
                   {"min_us", s.min_us}, {"max_us", s.max_us}, {"share", s.share}, {"gap_us", s.gap_us}, {"flops", s.flops},
                   {"bytes", s.bytes}, {"gflops", s.gflops()}, {"gbps", s.gbps()},
                   {"intensity", finite_or_null(place.intensity)}};
  if (!s.shape.empty()) j["shape"] = s.shape;
  if (roof.valid()) {
    j["bound"] = place.memory_bound ? "memory" : "compute";
    j["roof_fraction"] = place.fraction;
  }
  return j;
}

OpStats stats_from_json(const nlohmann::json& j) {
  OpStats s;
  s.op = j.at("op").get<std::string>();
  s.shape = j.value("shape", "");
  s.count = j.at("count").get<int64_t>();
  s.total_us = j.at("total_us").get<double>();
  s.median_us = j.value("median_us", 0.0);
  s.min_us = j.value("min_us", 0.0);
  s.max_us = j.value("max_us", 0.0);
  s.share = j.value("share", 0.0);
  s.gap_us = j.value("gap_us", 0.0);
  s.flops = j.value("flops", 0.0);
  s.bytes = j.value("bytes", 0.0);
  return s;
}

nlohmann::json timing_json(const TimingCheck& t) {
  return {{"submissions", t.submissions}, {"dispatches", t.dispatches}, {"dispatch_sum_us", t.dispatch_sum_us},
          {"gap_sum_us", t.gap_sum_us}, {"span_sum_us", t.span_sum_us}, {"ratio", t.ratio()}, {"covered", t.covered()}};
}

TimingCheck timing_from_json(const nlohmann::json& t) {
  TimingCheck c;
  c.submissions = t.value("submissions", int64_t(0));
  c.dispatches = t.value("dispatches", int64_t(0));
  c.dispatch_sum_us = t.value("dispatch_sum_us", 0.0);
  c.gap_sum_us = t.value("gap_sum_us", 0.0);
  c.span_sum_us = t.value("span_sum_us", 0.0);
  return c;
}

}  // namespace

nlohmann::json to_json(const Profile& p) {
  nlohmann::json ops = nlohmann::json::array(), by_op = nlohmann::json::array(), stages = nlohmann::json::array();
  for (const auto& s : p.ops) ops.push_back(stats_json(s, p.roof));
  for (const auto& s : p.by_op) by_op.push_back(stats_json(s, p.roof));
  for (const auto& s : p.stages) stages.push_back({{"name", s.name}, {"seconds", s.seconds}});
  nlohmann::json timing = timing_json(p.timing);
  timing["runs"] = nlohmann::json::array();
  for (const auto& t : p.run_timing) timing["runs"].push_back(timing_json(t));
  return {{"format", kProfileFormat},
          {"device", p.device},
          {"driver", p.driver},
          {"timestamps", {{"period_ns", p.timestamp_period_ns}, {"valid_bits", p.timestamp_valid_bits}}},
          {"workload", p.workload},
          {"warmup", p.warmup},
          {"repeats", p.repeats},
          {"host_seconds_per_run", p.host_seconds},
          {"gpu_us_per_run", p.gpu_us_per_run()},
          {"host_stages", stages},
          {"roof", to_json(p.roof)},
          {"timing", timing},
          {"ops", ops},
          {"by_op", by_op}};
}

Profile profile_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object() || j.value("format", "") != kProfileFormat)
    throw Error(what + ": not a vggt-edge profile (expected \"format\": \"" + kProfileFormat + "\")");
  try {
    Profile p;
    p.device = j.value("device", "");
    p.driver = j.value("driver", "");
    const auto ts = j.value("timestamps", nlohmann::json::object());
    p.timestamp_period_ns = ts.value("period_ns", 0.0);
    p.timestamp_valid_bits = ts.value("valid_bits", 0u);
    p.workload = j.value("workload", nlohmann::json::object());
    p.warmup = j.value("warmup", 0);
    p.repeats = std::max(j.value("repeats", 1), 1);
    p.host_seconds = j.value("host_seconds_per_run", 0.0);
    for (const auto& s : j.value("host_stages", nlohmann::json::array()))
      p.stages.push_back({s.at("name").get<std::string>(), s.at("seconds").get<double>()});
    if (j.contains("roof")) p.roof = roof_from_json(j.at("roof"));
    const auto& t = j.value("timing", nlohmann::json::object());
    p.timing = timing_from_json(t);
    for (const auto& r : t.value("runs", nlohmann::json::array())) p.run_timing.push_back(timing_from_json(r));
    for (const auto& s : j.at("ops")) p.ops.push_back(stats_from_json(s));
    for (const auto& s : j.at("by_op")) p.by_op.push_back(stats_from_json(s));
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw Error(what + ": malformed profile: " + e.what());
  }
}

Profile load_profile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not JSON: " + e.what());
  }
  return profile_from_json(j, path);
}

}  // namespace vge::profile
