#include "model/residency.h"

#include <algorithm>
#include <chrono>

#include "model/vggt.h"
#include "runtime/recorder.h"
#include "runtime/vk_check.h"

namespace vge::model {

namespace {

std::string gib(uint64_t bytes) { return format_bytes(bytes); }

// A floor of the weights' device bytes from the file alone (no dry run): the tensors under the
// modules the heads run, as the device holds them (quantised bytes as stored, others as fp32).
uint64_t weight_bytes_floor(const io::SafetensorsFile& file, const HeadSet& heads) {
  std::vector<std::string> prefixes{"aggregator."};
  if (heads.camera) prefixes.push_back("camera_head.");
  if (heads.depth) prefixes.push_back("depth_head.");
  if (heads.point) prefixes.push_back("point_head.");
  if (heads.track) prefixes.push_back("track_head.");
  uint64_t n = 0;
  for (const auto& name : file.names()) {
    if (std::none_of(prefixes.begin(), prefixes.end(), [&](const std::string& p) { return name.rfind(p, 0) == 0; }))
      continue;
    const auto& info = file.info(name);
    n += uint64_t(info.numel()) * (info.element_size == 1 ? 1 : 4);
  }
  return n;
}

}  // namespace

uint64_t residency_margin(uint64_t budget, uint64_t reserved_overhead) {
  return std::max(budget / 16, reserved_overhead);
}

ResidencyDecision decide_residency(uint64_t weight_bytes, uint64_t activation_peak, uint64_t in_use, uint64_t budget,
                                   uint64_t margin) {
  ResidencyDecision d;
  d.weight_bytes = weight_bytes;
  d.activation_peak = activation_peak;
  d.in_use = in_use;
  d.budget = budget;
  d.margin = margin;
  d.stream = d.needed() > budget;
  d.reason = std::string(d.stream ? "streamed per module" : "resident") + ": weights " + gib(weight_bytes) +
             " + activations " + gib(activation_peak) + (in_use ? " + in use " + gib(in_use) : std::string()) +
             " + margin " + gib(margin) + " = " + gib(d.needed()) + (d.stream ? " > " : " <= ") + "budget " +
             gib(budget);
  return d;
}

ResidencyDecision choose_residency(const Weights& weights, const VggtConfig& cfg, const HeadSet& heads, int64_t S,
                                   int64_t H, int64_t W, int64_t queries) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  Context& ctx = weights.ctx();
  Allocator& alloc = ctx.allocator();
  const uint64_t budget = alloc.stats().budget, in_use = alloc.stats().in_use;

  // Weights that cannot fit even alone (fp32 VGGT-1B on a 2 GiB heap): no dry run needed.
  const uint64_t floor = weight_bytes_floor(weights.file(), heads);
  if (in_use + floor + residency_margin(budget) > budget) {
    ResidencyDecision d = decide_residency(floor, 0, in_use, budget, residency_margin(budget));
    d.reason += " (weights alone do not fit; activations not measured)";
    d.seconds = seconds();
    return d;
  }

  VggtConfig dry_cfg = cfg;  // the DPT heads' floor: one frame per chunk
  dry_cfg.depth_head.frames_chunk_size = dry_cfg.point_head.frames_chunk_size =
      dry_cfg.track_feature_extractor.frames_chunk_size = 1;
  Weights dry(ctx, weights.file_ptr());
  dry.set_streaming(true);
  dry.set_placeholders(true);
  uint64_t peak = 0, peak_reserved = 0;
  try {
    alloc.reset_peak();
    Tensor images(ctx, {S, 3, H, W}, DType::F32, "images");
    Recorder rec(ctx);
    rec.set_memory_only(true);
    QueryPoints q;
    if (heads.track) q = grid_query_points(queries, W, H);
    Vggt(dry, dry_cfg, heads).forward(rec, images, nullptr, {}, heads.track ? &q : nullptr);
    peak = alloc.stats().peak_in_use;
    peak_reserved = alloc.stats().peak_reserved;
  } catch (const OutOfDeviceMemory& e) {
    ResidencyDecision d;
    d.budget = budget;
    d.in_use = in_use;
    d.seconds = seconds();
    d.reason = std::string("streamed per module: even streamed, the memory-only dry run ran out (") + e.what() + ")";
    return d;
  }
  const uint64_t activations = peak > in_use ? peak - in_use : 0;
  const uint64_t overhead = peak_reserved > peak ? peak_reserved - peak : 0;
  ResidencyDecision d = decide_residency(dry.loaded_bytes(), activations, in_use, budget,
                                         residency_margin(budget, overhead));
  d.measured = true;
  d.seconds = seconds();
  d.reason += " (activations: memory-only dry run, S=" + std::to_string(S) + " " + std::to_string(W) + "x" +
              std::to_string(H) + ", " + heads.to_string() + ", " + std::to_string(int(d.seconds * 1000 + 0.5)) + " ms)";
  return d;
}

ResidencyDecision apply_residency(const std::string& residency, Weights& weights, const VggtConfig& cfg,
                                  const HeadSet& heads, int64_t S, int64_t H, int64_t W, int64_t queries) {
  ResidencyDecision d;
  if (residency == "auto") {
    d = choose_residency(weights, cfg, heads, S, H, W, queries);
  } else if (residency == "stream" || residency == "resident") {
    d.stream = residency == "stream";
    d.budget = weights.ctx().allocator().stats().budget;
    d.reason = std::string(d.stream ? "streamed per module" : "resident") + ": --weights-residency " + residency;
  } else {
    throw UsageError("--weights-residency " + residency + ": auto, stream or resident");
  }
  weights.set_streaming(d.stream);
  return d;
}

}  // namespace vge::model
