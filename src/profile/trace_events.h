#pragma once
// Chrome trace-event JSON (the "JSON Object Format" that Perfetto and chrome://tracing
// open): one complete event ("ph":"X") per dispatch on a GPU track, host spans (model
// stages, aggregator blocks, op repetitions) on CPU tracks, tracks named by "M" metadata
// events. Times in µs from the first event.
//
// Alignment: GPU timestamps have their own clock. Each submission's dispatches are placed at
// the host time of its submit plus their offset from the submission's first timestamp, so
// GPU work lands right after the host call that submitted it. A submission that would
// overlap the previous one (clock skew) is shifted later; a dispatch whose begin timestamp
// still precedes the previous end (the recorder writes it at COMPUTE_SHADER after the barrier,
// so only a driver's coarse timestamps can do this) starts at that end, so each track is
// monotonic and free of overlaps.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "runtime/recorder.h"

namespace vge::profile {

// A span of host time (steady clock, µs: the clock of DispatchRecord::host_submit_us).
struct HostSpan {
  std::string track;  // CPU track (thread) name, e.g. "stages", "aggregator blocks"
  std::string name;
  double begin_us = 0, end_us = 0;
};

nlohmann::json chrome_trace(const std::vector<DispatchRecord>& dispatches, const std::vector<HostSpan>& host,
                            const std::string& device_name);

// Host steady clock in µs, as DispatchRecord::host_submit_us reads it.
double host_now_us();

}  // namespace vge::profile
