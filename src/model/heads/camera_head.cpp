#include "model/heads/camera_head.h"

#include "model/heads/head_act.h"
#include "ops/adaln_modulate.h"
#include "ops/copy_rows.h"
#include "ops/elementwise.h"
#include "runtime/vk_check.h"

namespace vge::model {

CameraHead::CameraHead(Weights& w, const CameraHeadConfig& cfg) : cfg_(cfg) {
  const bool ls = cfg.init_values.has_value() && *cfg.init_values != 0.0;
  for (int64_t i = 0; i < cfg.trunk_depth; ++i)
    trunk_.push_back(Block::load(w, "camera_head.trunk." + std::to_string(i), cfg.dim_in, cfg.num_heads, 1e-5f,
                                 /*qk_norm=*/false, ls));
  token_norm_ = LayerNorm::load(w, "camera_head.token_norm", 1e-5f);
  trunk_norm_ = LayerNorm::load(w, "camera_head.trunk_norm", 1e-5f);
  empty_pose_tokens_ = &w.get("camera_head.empty_pose_tokens", {1, 1, CameraHeadConfig::kTargetDim});
  embed_pose_ = Linear::load(w, "camera_head.embed_pose");
  modulation_ = Linear::load(w, "camera_head.poseLN_modulation.1");
  pose_branch_ = Mlp::load(w, "camera_head.pose_branch");
}

std::vector<std::vector<float>> CameraHead::forward(Recorder& rec, const TensorView& last) {
  Context& ctx = rec.ctx();
  const int64_t S = last.shape.at(0), P = last.shape.at(1), D = cfg_.dim_in, T9 = CameraHeadConfig::kTargetDim;
  if (last.shape.at(2) != D) throw Error("camera_head: tokens have " + std::to_string(last.shape[2]) + " channels, dim_in is " + std::to_string(D));

  // pose_tokens = token_norm(tokens[:, :, 0])
  Tensor pose_tokens(ctx, {1, S, D}, DType::F32, "camera_head.pose_tokens");
  ops::copy_rows(rec, last, 0, P * D, pose_tokens, 0, D, S, D);
  token_norm_.forward(rec, pose_tokens, pose_tokens);

  Tensor enc(ctx, {S, T9}, DType::F32, "camera_head.pred_pose_enc");
  Tensor delta(ctx, {S, T9}, DType::F32, "camera_head.delta");
  Tensor input(ctx, {S, D}, DType::F32, "camera_head.module_input");
  Tensor mod(ctx, {S, 3 * D}, DType::F32, "camera_head.modulation");
  Tensor x(ctx, {1, S, D}, DType::F32, "camera_head.tokens");
  Tensor hidden(ctx, {S, pose_branch_.fc1.out}, DType::F32, "camera_head.pose_branch.hidden");
  BlockWorkspace ws(ctx, S, D, trunk_.empty() ? 4 * D : trunk_[0].mlp.fc1.out);
  // empty_pose_tokens.expand(B, S, -1): S copies of the 9 values.
  ops::copy_rows(rec, *empty_pose_tokens_, 0, 0, enc, 0, T9, S, T9);

  std::vector<Tensor> per_iteration;
  for (int64_t it = 0; it < cfg_.num_iterations; ++it) {
    embed_pose_.forward(rec, enc, input);  // first iteration: embed_pose(empty_pose_tokens)
    ops::unary(rec, ops::Elementwise::Silu, input, input);
    modulation_.forward(rec, input, mod);
    ops::adaln_modulate(rec, pose_tokens, mod, 1e-6f, x);  // gate * modulate(adaln_norm(t)) + t
    for (auto& b : trunk_) b.forward(rec, x, ws, nullptr);
    trunk_norm_.forward(rec, x, x);
    pose_branch_.fc1.forward(rec, x.view().reshaped({S, D}), hidden, ops::Activation::Gelu);
    pose_branch_.fc2.forward(rec, hidden, it == 0 ? enc.view() : delta.view());
    if (it > 0) ops::add(rec, enc, delta, enc);  // pred_pose_enc = pred_pose_enc + delta
    Tensor snapshot(ctx, {S, T9}, DType::F32, "camera_head.pose_enc_iter");
    ops::copy_rows(rec, enc, 0, S * T9, snapshot, 0, S * T9, 1, S * T9);
    per_iteration.push_back(std::move(snapshot));
  }
  rec.run();

  std::vector<std::vector<float>> out;
  for (auto& t : per_iteration) {
    auto v = t.to_host(ctx);
    activate_pose(v, cfg_.trans_act, cfg_.quat_act, cfg_.fl_act);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace vge::model
