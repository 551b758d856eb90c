#include "model/aggregator.h"

#include <cstdio>

#include "ops/assemble_tokens.h"
#include "ops/copy_rows.h"
#include "ops/qk_norm_rope.h"
#include "runtime/vk_check.h"
#include "vggt_edge/interrupt.h"

namespace vge::model {

Aggregator::Aggregator(Weights& w, const VggtConfig& cfg)
    : w_(w), cfg_(cfg.aggregator), patch_embed_(w, "aggregator.patch_embed", cfg.dino) {
  const auto& a = cfg_;
  if (a.aa_block_size != 1 || a.aa_order != std::vector<std::string>{"frame", "global"})
    throw Error("aggregator: only aa_order [frame, global] with aa_block_size 1 is implemented (as VGGT-1B)");
  if (a.depth < 1) throw Error("aggregator: depth must be at least 1");
}

Block Aggregator::block(const char* kind, int64_t i) const {
  const bool ls = cfg_.init_values.has_value() && *cfg_.init_values != 0.0;
  return Block::load(w_, std::string("aggregator.") + kind + "." + std::to_string(i), cfg_.embed_dim, cfg_.num_heads,
                     float(cfg_.layernorm_eps), cfg_.qk_norm, ls);
}

AggregatorOutput Aggregator::forward(Recorder& rec, const TensorView& images, const std::set<int64_t>& keep,
                                     Capture* capture, const Progress& progress, DType layer_dtype) {
  Context& ctx = rec.ctx();
  const int64_t S = images.shape.at(0), H = images.shape.at(2), W = images.shape.at(3), ps = cfg_.patch_size;
  const int64_t C = cfg_.embed_dim, R = cfg_.num_register_tokens, start = cfg_.patch_start_idx();
  const int64_t gh = H / ps, gw = W / ps, P = start + gh * gw;
  if (patch_embed_.embed_dim() != C) throw Error("aggregator: DINO width differs from embed_dim");

  Tensor dino = patch_embed_.forward(rec, images, capture);  // [S, 1+R+gh*gw, C], normalised
  if (capture) capture->keep(rec, "dino.x_norm", dino, dino.shape());
  if (progress) progress("patch_embed", 1, 1);

  // Special tokens: set 0 (frame 0) and set 1 (other frames) of camera_token ++ register_token.
  const std::string special_key = "aggregator.special_tokens";
  if (!w_.has_cached(special_key)) {
    auto cam = w_.host("aggregator.camera_token"), reg = w_.host("aggregator.register_token");
    if (int64_t(cam.size()) != 2 * C || int64_t(reg.size()) != 2 * R * C)
      throw Error(w_.file().path().string() + ": aggregator.camera_token/register_token have unexpected sizes");
    std::vector<float> special(2 * (1 + R) * C);
    for (int64_t set = 0; set < 2; ++set) {
      std::copy_n(cam.begin() + set * C, C, special.begin() + set * (1 + R) * C);
      std::copy_n(reg.begin() + set * R * C, R * C, special.begin() + set * (1 + R) * C + C);
    }
    w_.derived(special_key, {2, 1 + R, C}, special);
  }
  Tensor tokens(ctx, {S, P, C}, DType::F32, "aggregator.tokens");
  const int64_t dino_T = patch_embed_.special_tokens() + gh * gw;
  ops::assemble_tokens(rec, w_.get(special_key), {dino.view(), dino_T * C, patch_embed_.special_tokens() * C}, nullptr, 0,
                       tokens);
  rec.run();
  dino = Tensor();

  // RoPE table: positions 0 (special) .. max(gh, gw) (patches start at 1).
  RopeContext rope;
  const bool use_rope = cfg_.rope_freq > 0;
  if (use_rope) {
    const int64_t d = C / cfg_.num_heads, max_pos = std::max(gh, gw) + 1;
    const std::string key = "aggregator.rope@" + std::to_string(max_pos);
    if (!w_.has_cached(key)) w_.derived(key, {2 * max_pos * (d / 2)}, ops::rope_table(d, max_pos, float(cfg_.rope_freq)));
    rope.table = &w_.get(key);
    rope.max_pos = max_pos;
    rope.grid = {P, start, gw};
  }

  AggregatorOutput out;
  out.patch_start_idx = start;
  out.tokens_per_frame = P;
  out.grid_h = gh;
  out.grid_w = gw;
  BlockWorkspace ws(ctx, S * P, C, int64_t(double(C) * cfg_.mlp_ratio), P);  // frame attention: P tokens per entry
  for (int64_t i = 0; i < cfg_.depth; ++i) {
    const bool kept = keep.count(i) != 0;
    Tensor entry = kept ? Tensor(ctx, {S, P, 2 * C}, layer_dtype, "aggregator.output." + std::to_string(i)) : Tensor();
    const Block frame = block("frame_blocks", i), global = block("global_blocks", i);
    frame.forward(rec, tokens.view(), ws, use_rope ? &rope : nullptr);  // batches = frames
    if (kept) ops::copy_rows(rec, tokens, 0, C, entry, 0, 2 * C, S * P, C);
    global.forward(rec, tokens.view().reshaped({1, S * P, C}), ws, use_rope ? &rope : nullptr);
    if (kept) ops::copy_rows(rec, tokens, 0, C, entry, C, 2 * C, S * P, C);
    rec.run();
    w_.done_with("aggregator.frame_blocks." + std::to_string(i) + ".");
    w_.done_with("aggregator.global_blocks." + std::to_string(i) + ".");
    if (kept) {
      if (capture) {
        char name[64];
        std::snprintf(name, sizeof name, "inter.aggregator.tokens.%02lld", (long long)i);
        capture->keep(rec, name, entry, {1, S, P, 2 * C});
        rec.run();
      }
      out.layers.emplace(i, std::move(entry));
    }
    if (progress) progress("aggregator", i + 1, cfg_.depth);
    throw_if_stopped("aggregator " + std::to_string(i + 1) + "/" + std::to_string(cfg_.depth));
  }
  return out;
}

}  // namespace vge::model
