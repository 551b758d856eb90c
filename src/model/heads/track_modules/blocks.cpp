#include "model/heads/track_modules/blocks.h"

#include <algorithm>
#include <cmath>

#include "ops/avg_pool2x2_nhwc.h"
#include "ops/copy_rows.h"
#include "ops/corr_sample.h"
#include "ops/elementwise.h"
#include "runtime/vk_check.h"

namespace vge::model::track {

namespace {
constexpr float kLayerNormEps = 1e-5f;
}

EfficientUpdateFormer::EfficientUpdateFormer(Weights& w, const std::string& p, const TrackerConfig& cfg)
    : w_(w), prefix_(p) {
  input_dim_ = cfg.transformer_dim();
  hidden_ = cfg.hidden_size;
  output_dim_ = cfg.flow_head_out();
  heads_ = cfg.updateformer_num_heads;
  input_norm_ = LayerNorm::load(w, p + ".input_norm", kLayerNormEps);
  input_transform_ = Linear::load(w, p + ".input_transform");
  output_norm_ = LayerNorm::load(w, p + ".output_norm", kLayerNormEps);
  flow_head_ = Linear::load(w, p + ".flow_head");
  if (input_transform_.in != input_dim_ || input_transform_.out != hidden_ || flow_head_.out != output_dim_)
    throw Error(w.file().path().string() + ": " + p + ": input_transform/flow_head shapes do not match the config (" +
                std::to_string(input_dim_) + " → " + std::to_string(hidden_) + " → " + std::to_string(output_dim_) + ")");
  const int64_t space_depth = cfg.use_spaceatt ? cfg.depth : 0;
  for (int64_t i = 0; i < cfg.depth; ++i)
    time_blocks_.push_back(AttnBlock::load(w, p + ".time_blocks." + std::to_string(i), hidden_, heads_));
  for (int64_t i = 0; i < space_depth; ++i) {
    const std::string n = std::to_string(i);
    space_virtual_blocks_.push_back(AttnBlock::load(w, p + ".space_virtual_blocks." + n, hidden_, heads_));
    space_point2virtual_blocks_.push_back(CrossAttnBlock::load(w, p + ".space_point2virtual_blocks." + n, hidden_, heads_));
    space_virtual2point_blocks_.push_back(CrossAttnBlock::load(w, p + ".space_virtual2point_blocks." + n, hidden_, heads_));
  }
  if (space_depth > 0) {
    // virual_tracks [1, V, 1, C] (the reference's spelling).
    const std::string vn = p + ".virual_tracks";
    const Shape want{1, cfg.num_virtual_tracks, 1, hidden_};
    if (w.shape(vn) != want)
      throw Error(w.file().path().string() + ": " + vn + ": got " + shape_string(w.shape(vn)) + ", expected " +
                  shape_string(want));
    virtual_tokens_ = w.host(vn);
    virtual_tracks_ = cfg.num_virtual_tracks;
  }
}

void EfficientUpdateFormer::forward(Recorder& rec, const TensorView& input, int64_t N, int64_t S, const TensorView& flow) {
  Context& ctx = rec.ctx();
  if (input.shape != Shape({N * S, input_dim_}))
    throw Error("EfficientUpdateFormer: input must be " + shape_string({N * S, input_dim_}) + ", got " + shape_string(input.shape));
  const int64_t C = hidden_, V = virtual_tracks_, P = N * S;
  // Points and virtual tracks live in two tensors, both track-major ([tracks, S, C]): time
  // attention is per track, so each runs on its own rows; space attention reads them by
  // frame through strides (SeqLayout). Separate tensors keep every binding offset at 0.
  Tensor normed(ctx, {P, input_dim_}, DType::F32, "updateformer.input_norm");
  Tensor points(ctx, {P, C}, DType::F32, "updateformer.points"), init(ctx, {P, C}, DType::F32, "updateformer.init");
  input_norm_.forward(rec, input, normed);
  input_transform_.forward(rec, normed, init);
  ops::copy_rows(rec, init, 0, C, points, 0, C, P, C);
  Tensor virt;
  if (V > 0) {
    // virual_tracks.repeat(B, 1, T, 1): row v*S + s = virual_tracks[v] (a host repeat of V×C values).
    std::vector<float> rep(size_t(V * S * C));
    for (int64_t v = 0; v < V; ++v)
      for (int64_t s = 0; s < S; ++s) std::copy_n(virtual_tokens_.begin() + v * C, C, rep.begin() + (v * S + s) * C);
    virt = Tensor::from_host(ctx, {V * S, C}, rep.data(), "updateformer.virtual");
  }
  const int64_t hidden_dim = time_blocks_.empty() ? 4 * C : time_blocks_[0].mlp.fc1.out;
  AttnWorkspace ws(ctx, std::max(P, V * S), C, hidden_dim);

  const SeqLayout point_time{N, S, S, 1}, virt_time{V, S, S, 1};  // per track, over frames
  const SeqLayout point_space{S, N, 1, S}, virt_space{S, V, 1, S};  // per frame, over tracks
  const size_t space_every = space_virtual_blocks_.empty() ? 0 : time_blocks_.size() / space_virtual_blocks_.size();
  size_t j = 0;
  for (size_t i = 0; i < time_blocks_.size(); ++i) {
    time_blocks_[i].forward(rec, points, point_time, ws);
    if (V > 0) time_blocks_[i].forward(rec, virt, virt_time, ws);
    if (space_every > 0 && i % space_every == 0 && j < space_virtual_blocks_.size()) {
      space_virtual2point_blocks_[j].forward(rec, virt, virt_space, points, point_space, ws);
      space_virtual_blocks_[j].forward(rec, virt, virt_space, ws);
      space_point2virtual_blocks_[j].forward(rec, points, point_space, virt, virt_space, ws);
      ++j;
    }
  }
  ops::add(rec, points, init, points);  // tokens + init_tokens (point tracks only)
  Tensor out_normed(ctx, {P, C}, DType::F32, "updateformer.output_norm");
  output_norm_.forward(rec, points, out_normed);
  flow_head_.forward(rec, out_normed, flow);
  rec.run();  // the scratch tensors above die with this call
}

CorrBlock::CorrBlock(Recorder& rec, const TensorView& fmaps, int64_t num_levels, int64_t radius)
    : level0_(fmaps), radius_(radius) {
  if (fmaps.shape.size() != 4) throw Error("CorrBlock: fmaps must be [S, H, W, C], got " + shape_string(fmaps.shape));
  if (num_levels < 1) throw Error("CorrBlock: num_levels must be positive");
  levels_.push_back(level0_);
  for (int64_t l = 1; l < num_levels; ++l) {
    const Shape& s = levels_.back().shape;
    // F.avg_pool2d(2, 2) of a 1-pixel side is empty: the official model fails there too.
    if (s[1] < 2 || s[2] < 2)
      throw Error("track head: correlation pyramid level " + std::to_string(l) + " would be empty (level " +
                  std::to_string(l - 1) + " is " + std::to_string(s[1]) + "x" + std::to_string(s[2]) + "); " +
                  std::to_string(num_levels) + " corr_levels need feature maps of at least " +
                  std::to_string(int64_t(1) << (num_levels - 1)) + " pixels per side (images of " +
                  std::to_string(int64_t(2) << (num_levels - 1)) + " for the 1B model's down_ratio 2)");
    Tensor next(rec.ctx(), {s[0], s[1] / 2, s[2] / 2, s[3]}, DType::F32, "corr_block.level" + std::to_string(l));
    ops::avg_pool2x2_nhwc(rec, levels_.back(), next);
    levels_.push_back(next.view());
    pooled_.push_back(std::move(next));
  }
}

void CorrBlock::corr_sample(Recorder& rec, const TensorView& targets, const TensorView& coords, const TensorView& out) const {
  const int64_t R = (2 * radius_ + 1) * (2 * radius_ + 1);
  for (size_t l = 0; l < levels_.size(); ++l)
    ops::corr_sample(rec, levels_[l], targets, coords, 1.f / float(int64_t(1) << l), radius_, out, int64_t(l) * R);
}

}  // namespace vge::model::track
