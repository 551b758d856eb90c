#pragma once
// Aggregation of timed dispatches (runtime/recorder.h DispatchRecord) by op and shape, and
// the check that the per-dispatch timings account for the GPU's wall time.
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/recorder.h"

namespace vge::profile {

// One (op, shape) over every timed repetition.
struct OpStats {
  std::string op, shape;
  int64_t count = 0;  // dispatches
  double total_us = 0, median_us = 0, min_us = 0, max_us = 0;
  double share = 0;   // total_us / every op's total
  // GPU time between the previous dispatch's end and this one's begin, same submission:
  // what the barrier, pipeline and descriptor binds and push constants before each
  // dispatch cost the queue (~25 µs per dispatch on llvmpipe). Not in total_us.
  double gap_us = 0;
  double flops = 0, bytes = 0;  // per dispatch (mean over the dispatches)

  double gflops() const { return total_us > 0 ? flops * double(count) / total_us * 1e-3 : 0; }
  double gbps() const { return total_us > 0 ? bytes * double(count) / total_us * 1e-3 : 0; }
};

// Records without a timestamp (gpu_us < 0) are skipped. Sorted by total, largest first.
std::vector<OpStats> aggregate_by_op_shape(const std::vector<DispatchRecord>& records);
// The same, all shapes of an op together (shape left empty).
std::vector<OpStats> aggregate_by_op(const std::vector<DispatchRecord>& records);

// Sum of dispatch durations against the GPU's wall time, submission by submission
// (first begin → last end of each): what barriers, gaps and per-dispatch overheads
// outside the timestamp pairs cost. A submission is a run of records sharing host_submit_us.
struct TimingCheck {
  int64_t submissions = 0;
  int64_t dispatches = 0;
  double dispatch_sum_us = 0;
  double gap_sum_us = 0;  // launch gaps inside submissions (OpStats::gap_us)
  double span_sum_us = 0;
  // What the dispatch timings alone account for.
  double ratio() const { return span_sum_us > 0 ? dispatch_sum_us / span_sum_us : 0; }
  // With the launch gaps: 1 unless timestamps overlap.
  double covered() const { return span_sum_us > 0 ? (dispatch_sum_us + gap_sum_us) / span_sum_us : 0; }
};
TimingCheck check_timing(const std::vector<DispatchRecord>& records);

// Per record: its launch gap (see OpStats::gap_us); 0 for a submission's first dispatch and
// for records without timestamps.
std::vector<double> launch_gaps(const std::vector<DispatchRecord>& records);

double median_of(std::vector<double> v);

}  // namespace vge::profile
