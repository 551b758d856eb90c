#pragma once
// Runs what `vggt-edge profile` measures: warm-up runs first (pipeline compiles, first touch
// of memory, weight uploads), then timed runs with every dispatch's timestamps kept, and the
// host spans the trace's CPU tracks show.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "profile/op_workloads.h"
#include "profile/profile_data.h"
#include "profile/trace_events.h"
#include "runtime/recorder.h"

namespace vge::profile {

struct TimedRuns {
  std::vector<DispatchRecord> records;  // the timed runs' dispatches, in order
  std::vector<size_t> run_ends;         // records of timed run i end at run_ends[i]
  std::vector<HostSpan> host;           // runs, model stages, aggregator blocks
  std::vector<StageTime> stages;        // model stages, mean over the timed runs
  double host_seconds = 0;              // wall time of one timed run (mean)
  nlohmann::json workload = nlohmann::json::object();
};

// Called as (what, done, total) for progress display; may be empty.
using ProgressFn = std::function<void(const std::string& what, int64_t done, int64_t total)>;

struct ModelRunOptions {
  std::string weights, config;  // config empty: VGGT-1B
  int64_t frames = 1;
  int64_t width = 0, height = 0;  // 0: the config's img_size
  std::string heads = "camera,depth,point";
  std::string residency = "auto";  // auto | stream | resident
  int warmup = 1, repeats = 1;
  int64_t queries = 256;  // track head: query points on a grid over frame 0
};

TimedRuns run_model(Context& ctx, const ModelRunOptions& o, const ProgressFn& progress = {});
TimedRuns run_op(Context& ctx, const OpWorkload& w, int warmup, int repeats);

// Profile of timed runs: the aggregation plus device and workload (roof left to the caller).
Profile to_profile(const Context& ctx, const TimedRuns& runs, int warmup, int repeats);

}  // namespace vge::profile
