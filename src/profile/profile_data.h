#pragma once
// A finished profile: what ran, the device's roof, the per-(op, shape) table and the
// timing check; written as the JSON of `vggt-edge profile --json` and read back by
// `--compare`. Format "vggt-edge-profile/1": totals are over all timed repetitions;
// divide by "repeats" for one run.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "profile/op_stats.h"
#include "profile/roofline.h"

namespace vge::profile {

inline constexpr const char* kProfileFormat = "vggt-edge-profile/1";

struct StageTime {
  std::string name;
  double seconds = 0;  // host wall time, mean over the timed repetitions
};

struct Profile {
  std::string device, driver;
  double timestamp_period_ns = 0;  // the queue's timestamp tick and valid bits (the raw data's resolution)
  uint32_t timestamp_valid_bits = 0;
  nlohmann::json workload = nlohmann::json::object();  // {"kind": "model"|"op", ...}
  int warmup = 0, repeats = 1;
  Roof roof;
  TimingCheck timing;
  std::vector<TimingCheck> run_timing;  // the same check for each timed run (load on a shared machine shows here)
  double host_seconds = 0;  // wall time of one timed run (mean)
  std::vector<StageTime> stages;
  std::vector<OpStats> ops;    // by op and shape
  std::vector<OpStats> by_op;  // by op

  double gpu_us_per_run() const;
};

// Aggregates the timed records into a profile (roof, device and workload filled by the caller).
Profile summarize(const std::vector<DispatchRecord>& records, int repeats);

nlohmann::json to_json(const Profile& p);
// Throws vge::Error naming `what` (the file) when the JSON is not a profile.
Profile profile_from_json(const nlohmann::json& j, const std::string& what);
Profile load_profile(const std::string& path);

}  // namespace vge::profile
