#include "model/layers/vision_transformer.h"

#include "model/layers/pos_embed.h"
#include "ops/assemble_tokens.h"
#include "ops/patch_im2col.h"
#include "runtime/vk_check.h"
#include "vggt_edge/interrupt.h"

namespace vge::model {

DinoVisionTransformer::DinoVisionTransformer(Weights& w, const std::string& prefix, const DinoConfig& cfg)
    : w_(w), prefix_(prefix), cfg_(cfg) {
  const int64_t C = cfg.embed_dim, ps = cfg.patch_size;
  // Conv2d(3, C, ps, stride=ps) weight [C, 3, ps, ps] is the GEMM weight [C, 3*ps*ps] as stored.
  const std::string conv = prefix + ".patch_embed.proj.weight";
  if (w.shape(conv) != Shape{C, 3, ps, ps})
    throw Error(w.file().path().string() + ": " + conv + ": got " + shape_string(w.shape(conv)) + ", expected " +
                shape_string({C, 3, ps, ps}));
  patch_proj_.weight = &w.gemm(conv, quant::GemmLayout::Linear);
  patch_proj_.bias = &w.get(prefix + ".patch_embed.proj.bias", {C});
  patch_proj_.in = 3 * ps * ps;
  patch_proj_.out = C;
  norm_ = LayerNorm::load(w, prefix + ".norm", float(cfg.layernorm_eps));
}

const Tensor& DinoVisionTransformer::pos_embed_for(int64_t gh, int64_t gw) {
  const std::string key = prefix_ + ".pos_embed@" + std::to_string(gh) + "x" + std::to_string(gw);
  if (w_.has_cached(key)) return w_.get(key);
  auto pe = interpolate_pos_encoding(w_.host(prefix_ + ".pos_embed"), cfg_.embed_dim, gh, gw, cfg_.interpolate_antialias);
  return w_.derived(key, {1 + gh * gw, cfg_.embed_dim}, pe);
}

Tensor DinoVisionTransformer::forward(Recorder& rec, const TensorView& images, Capture* capture) {
  Context& ctx = rec.ctx();
  if (images.shape.size() != 4 || images.shape[1] != 3)
    throw Error("patch_embed: images must be [F, 3, H, W], got " + shape_string(images.shape));
  const int64_t F = images.shape[0], H = images.shape[2], W = images.shape[3], ps = cfg_.patch_size;
  if (H % ps || W % ps)
    throw Error("image size " + std::to_string(W) + "x" + std::to_string(H) + " is not a multiple of the patch size " +
                std::to_string(ps));
  const int64_t gh = H / ps, gw = W / ps, P = gh * gw, C = cfg_.embed_dim, R = cfg_.num_register_tokens, T = 1 + R + P;

  // Patch embed: normalise + unfold, then one GEMM with the conv weight.
  Tensor col(ctx, {F * P, 3 * ps * ps}, DType::F32, "patch_embed.col");
  Tensor patches(ctx, {F * P, C}, DType::F32, "patch_embed.out");
  ops::patch_im2col(rec, images, ps, kImagenetMean, kImagenetStd, col);
  patch_proj_.forward(rec, col, patches);
  if (capture) capture->keep(rec, "inter.dino.patch_embed_conv_tokens", patches, {F, P, C});

  // x = cat(cls + pos[0], registers, patches + pos[1:]) — registers carry no position.
  const Tensor& pos = pos_embed_for(gh, gw);
  const std::string special_key = prefix_ + ".special@" + std::to_string(gh) + "x" + std::to_string(gw);
  if (!w_.has_cached(special_key)) {
    auto cls = w_.host(prefix_ + ".cls_token"), reg = w_.host(prefix_ + ".register_tokens");
    auto pe = pos.to_host(ctx);
    std::vector<float> special((1 + R) * C);
    for (int64_t c = 0; c < C; ++c) special[c] = cls[c] + pe[c];
    std::copy(reg.begin(), reg.end(), special.begin() + C);
    w_.derived(special_key, {1, 1 + R, C}, special);
  }
  Tensor x(ctx, {F, T, C}, DType::F32, "dino.tokens");
  const TensorView posv = pos.view();
  ops::assemble_tokens(rec, w_.get(special_key), {patches.view(), P * C, 0}, &posv, 1, x);
  if (capture) capture->keep(rec, "inter.dino.pos_embed_interpolated", pos, {1, 1 + P, C});
  rec.run();  // before `col` and `patches` go: freed memory must not be read by pending dispatches
  col = Tensor();
  patches = Tensor();

  BlockWorkspace ws(ctx, F * T, C, int64_t(double(C) * cfg_.mlp_ratio), T);  // attention within each frame
  const bool ls = cfg_.init_values.has_value() && *cfg_.init_values != 0.0;
  for (int64_t i = 0; i < cfg_.depth; ++i) {
    const std::string p = prefix_ + ".blocks." + std::to_string(i);
    const Block b = Block::load(w_, p, C, cfg_.num_heads, float(cfg_.layernorm_eps), cfg_.qk_norm, ls);
    b.forward(rec, x, ws, nullptr);
    rec.run();  // one submission per block: progress and bounded command buffers
    w_.done_with(p + ".");
    // Ctrl-C stops here too: the 24 blocks of VGGT-1B's DINO at 4 frames of 518² take about a minute.
    throw_if_stopped("patch_embed block " + std::to_string(i + 1) + "/" + std::to_string(cfg_.depth));
  }
  if (capture) capture->keep(rec, "inter.dino.x_prenorm", x, {F, T, C});
  norm_.forward(rec, x, x);
  rec.run();
  return x;
}

}  // namespace vge::model
