#pragma once
// `--weights-residency auto`: keep every weight on the device (resident, fastest) only when the
// weights AND the forward pass's activations fit the device budget; otherwise stream them per
// module (model/weights.h). The activation peak is measured, not guessed: a memory-only dry run
// (Recorder::set_memory_only) of the actual forward pass — same frames, size, heads, queries —
// with placeholder weights (allocated, not read) streamed per module and the DPT heads one frame
// per chunk (their floor: a real run sizes its chunks to what the budget has left, at most 75 %
// of it, so the heads adapt to resident weights by themselves). Cost: recording only, no kernel
// runs and no checkpoint reads (~0.1 s for the tiny test model; see residency.cpp for VGGT-1B).
//
// The figure is conservative: the dry run's peak also holds the streamed module's weights at that
// moment (at most max_held_bytes, one block or one head), counted again inside weight_bytes.
#include <cstdint>
#include <string>

#include "model/config.h"
#include "model/weights.h"

namespace vge::model {

struct ResidencyDecision {
  bool stream = true;
  bool measured = false;         // a dry run measured the activations (false: weights alone decided)
  uint64_t weight_bytes = 0;     // device bytes of every weight the requested heads read
  uint64_t activation_peak = 0;  // peak device bytes of the forward pass besides the weights
  uint64_t in_use = 0;           // device bytes already held by others when deciding
  uint64_t margin = 0;           // kept free: block rounding and fragmentation (reserved > in use)
  uint64_t budget = 0;           // the allocator's budget
  double seconds = 0;            // time the decision took (the dry run)
  std::string reason;            // one line with the figures, for progress output and reports

  uint64_t needed() const { return in_use + weight_bytes + activation_peak + margin; }
};

// The margin kept free on a budget: 1/16 of it (128 MiB of lavapipe's 2 GiB), or more when the
// dry run saw more reserved than in use (block rounding) — the allocator fails on reserved bytes.
uint64_t residency_margin(uint64_t budget, uint64_t reserved_overhead = 0);

// Pure: resident iff in_use + weight_bytes + activation_peak + margin <= budget (fills `reason`).
ResidencyDecision decide_residency(uint64_t weight_bytes, uint64_t activation_peak, uint64_t in_use, uint64_t budget,
                                   uint64_t margin);

// Measures (the dry run above on `weights`' checkpoint and device) and decides for a forward
// pass of S frames of W x H with `heads` (queries: the track head's query count). Leaves the
// allocator's peak_in_use raised by the dry run: call before the run's own reset_peak().
ResidencyDecision choose_residency(const Weights& weights, const VggtConfig& cfg, const HeadSet& heads, int64_t S,
                                   int64_t H, int64_t W, int64_t queries = 256);

// `residency` "auto" | "stream" | "resident" applied to `weights` (auto: choose_residency). The
// returned decision says what was used and why; throws vge::Error for another word.
ResidencyDecision apply_residency(const std::string& residency, Weights& weights, const VggtConfig& cfg,
                                  const HeadSet& heads, int64_t S, int64_t H, int64_t W, int64_t queries = 256);

}  // namespace vge::model
