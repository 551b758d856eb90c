#include "model/vggt.h"

#include <cstdlib>

#include <chrono>
#include <cmath>

#include "runtime/vk_check.h"
#include "vggt_edge/interrupt.h"

namespace vge::model {

DType layer_storage(Context& ctx, int64_t S, int64_t tokens_per_frame, int64_t C, size_t kept_layers) {
  const char* env = std::getenv("VGGT_EDGE_LAYER_STORAGE");
  const std::string forced = env ? env : "";
  if (forced == "fp32") return DType::F32;
  if (!ctx.caps().storage_16bit) return DType::F32;
  if (forced == "fp16") return DType::F16;
  const double fp32_bytes = double(kept_layers) * double(S) * double(tokens_per_frame) * double(2 * C) * 4.0;
  return fp32_bytes > double(ctx.allocator().stats().budget) / 4 ? DType::F16 : DType::F32;
}

Vggt::Vggt(Weights& w, const VggtConfig& cfg, const HeadSet& heads) : w_(w), cfg_(cfg), heads_(heads) {}

QueryPoints grid_query_points(int64_t n, int64_t W, int64_t H) {
  if (n <= 0 || W <= 0 || H <= 0) throw Error("grid_query_points: n, W and H must be positive");
  // cols/rows ≈ W/H and cols·rows ≈ n.
  const int64_t cols = std::max<int64_t>(1, std::llround(std::sqrt(double(n) * double(W) / double(H))));
  const int64_t rows = std::max<int64_t>(1, (n + cols - 1) / cols);
  QueryPoints q;
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols && int64_t(q.xy.size()) / 2 < n; ++c) {
      q.xy.push_back(float((double(c) + 0.5) * double(W) / double(cols)));
      q.xy.push_back(float((double(r) + 0.5) * double(H) / double(rows)));
    }
  q.shape = {int64_t(q.xy.size()) / 2, 2};
  return q;
}

std::set<int64_t> Vggt::layers_needed() const {
  std::set<int64_t> keep;
  if (heads_.camera) keep.insert(cfg_.aggregator.depth - 1);
  if (heads_.depth) keep.insert(cfg_.depth_head.intermediate_layer_idx.begin(), cfg_.depth_head.intermediate_layer_idx.end());
  if (heads_.point) keep.insert(cfg_.point_head.intermediate_layer_idx.begin(), cfg_.point_head.intermediate_layer_idx.end());
  if (heads_.track)
    keep.insert(cfg_.track_feature_extractor.intermediate_layer_idx.begin(),
                cfg_.track_feature_extractor.intermediate_layer_idx.end());
  return keep;
}

VggtOutputs Vggt::forward(Recorder& rec, const TensorView& images, Capture* capture, const Progress& progress,
                          const QueryPoints* query_points) {
  if (images.shape.size() != 4 || images.shape[1] != 3)
    throw Error("images must be [S, 3, H, W], got " + shape_string(images.shape));
  // Checked before the aggregator runs: a bad query fails fast.
  if (heads_.track) {
    if (!query_points) throw Error("the track head needs query points [N, 2] (x, y pixels in frame 0)");
    check_query_points(query_points->shape, query_points->xy);
  }
  VggtOutputs out;
  out.S = images.shape[0];
  out.H = images.shape[2];
  out.W = images.shape[3];
  std::set<int64_t> keep = layers_needed();
  if (capture)
    for (int64_t i = 0; i < cfg_.aggregator.depth; ++i) keep.insert(i);
  using Clock = std::chrono::steady_clock;
  auto mark = Clock::now();
  auto lap = [&](const std::string& stage) {
    const auto now = Clock::now();
    out.stage_seconds.emplace_back(stage, std::chrono::duration<double>(now - mark).count());
    mark = now;
  };
  // The aggregator reports the end of its DINO patch embed through progress: split the time there.
  const Progress timed = [&](const std::string& stage, int64_t done, int64_t total) {
    if (stage == "patch_embed" && done == total) lap("patch_embed");
    if (progress) progress(stage, done, total);
  };
  const auto& a = cfg_.aggregator;
  const int64_t P = a.patch_start_idx() + (out.H / a.patch_size) * (out.W / a.patch_size);
  out.layer_storage = capture ? DType::F32 : layer_storage(rec.ctx(), out.S, P, a.embed_dim, keep.size());
  AggregatorOutput agg = Aggregator(w_, cfg_).forward(rec, images, keep, capture, timed, out.layer_storage);
  w_.done_with("aggregator.");
  lap("aggregator");
  // After each head: release its weights (when streaming), time it, report progress.
  auto finish = [&](const std::string& head) {
    w_.done_with(head + ".");
    lap(head);
    if (progress) progress(head, 1, 1);
    throw_if_stopped(head);
  };
  if (heads_.camera) {
    out.pose_enc_list = CameraHead(w_, cfg_.camera_head).forward(rec, agg.layers.at(cfg_.aggregator.depth - 1));
    out.pose_enc = out.pose_enc_list.back();
    finish("camera_head");
  }
  auto run_dpt = [&](const std::string& head, const DptHeadConfig& cfg, std::vector<float>& preds,
                     std::vector<float>& conf) {
    DptOutputs o = DptHead(w_, head, cfg).forward(rec, agg, out.S, out.H, out.W, capture);
    preds = std::move(o.preds);
    conf = std::move(o.conf);
    finish(head);
  };
  if (heads_.depth) run_dpt("depth_head", cfg_.depth_head, out.depth, out.depth_conf);
  if (heads_.point) run_dpt("point_head", cfg_.point_head, out.world_points, out.world_points_conf);
  if (heads_.track) {
    TrackHeadOutputs t = TrackHead(w_, cfg_).forward(rec, agg, out.S, out.H, out.W, query_points->xy, capture);
    out.N = query_points->shape[0];
    out.track_list = std::move(t.track_list);
    if (!out.track_list.empty()) out.track = out.track_list.back();
    out.vis = std::move(t.vis);
    out.conf = std::move(t.conf);
    finish("track_head");
  }
  return out;
}

}  // namespace vge::model
