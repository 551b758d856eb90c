#include "model/heads/dpt_head.h"

#include "model/heads/head_act.h"
#include "model/heads/head_utils.h"
#include "ops/conv_transpose2d.h"
#include "ops/copy_rows.h"
#include "ops/elementwise.h"
#include "ops/layer_norm.h"
#include "ops/resize_bilinear.h"
#include "runtime/vk_check.h"
#include "vggt_edge/interrupt.h"

namespace vge::model {

Conv Conv::load(Weights& w, const std::string& prefix, int64_t stride, int64_t pad, bool bias) {
  const Shape s = w.shape(prefix + ".weight");
  if (s.size() != 4) throw Error(w.file().path().string() + ": " + prefix + ".weight: got " + shape_string(s) + ", expected a 4-D conv weight");
  Conv c;
  c.out = s[0];
  c.in = s[1];
  c.shape = {s[2], s[3], stride, pad};
  c.weight = &w.gemm(prefix + ".weight", quant::GemmLayout::Conv2d);  // [OC, KH*KW*C]
  if (bias) c.bias = &w.get(prefix + ".bias", {c.out});
  return c;
}

Conv Conv::load_transpose(Weights& w, const std::string& prefix) {
  const Shape s = w.shape(prefix + ".weight");  // [C, OC, k, k]
  if (s.size() != 4 || s[2] != s[3]) throw Error(w.file().path().string() + ": " + prefix + ".weight: got " + shape_string(s));
  Conv c;
  c.transpose = true;
  c.in = s[0];
  c.out = s[1];
  const int64_t k = s[2];
  c.shape = {k, k, k, 0};
  c.weight = &w.gemm(prefix + ".weight", quant::GemmLayout::ConvTranspose2d);  // [k*k*OC, C]
  c.bias = &w.derived(prefix + ".bias@gemm", {k * k * c.out}, ops::tile_bias(w.host(prefix + ".bias"), k * k));
  return c;
}

Shape Conv::output_shape(const Shape& x) const {
  if (transpose) return {x[0], x[1] * shape.kh, x[2] * shape.kw, out};
  return {x[0], (x[1] + 2 * shape.pad - shape.kh) / shape.stride + 1, (x[2] + 2 * shape.pad - shape.kw) / shape.stride + 1, out};
}

void Conv::forward(Recorder& rec, const TensorView& x, const TensorView& y, ops::Activation act) const {
  const TensorView b = bias ? bias->view() : TensorView{};
  if (transpose)
    ops::conv_transpose2d(rec, x, *weight, bias ? &b : nullptr, shape.kh, y);
  else
    ops::conv2d(rec, x, *weight, bias ? &b : nullptr, shape, y, act);
}

DptHead::DptHead(Weights& w, const std::string& p, const DptHeadConfig& cfg) : w_(w), prefix_(p), cfg_(cfg) {
  if (cfg.out_channels.size() != 4 || cfg.intermediate_layer_idx.size() != 4)
    throw Error(p + ": DPT heads read exactly 4 layers");
  norm_w_ = &w.get(p + ".norm.weight", {cfg.dim_in});
  norm_b_ = &w.get(p + ".norm.bias", {cfg.dim_in});
  for (int i = 0; i < 4; ++i) projects_.push_back(Conv::load(w, p + ".projects." + std::to_string(i), 1, 0));
  resize_.push_back(Conv::load_transpose(w, p + ".resize_layers.0"));
  resize_.push_back(Conv::load_transpose(w, p + ".resize_layers.1"));
  resize_.push_back(Conv{});  // resize_layers.2 = nn.Identity
  resize_.push_back(Conv::load(w, p + ".resize_layers.3", 2, 1));
  for (int i = 1; i <= 4; ++i)
    layer_rn_.push_back(Conv::load(w, p + ".scratch.layer" + std::to_string(i) + "_rn", 1, 1, /*bias=*/false));
  for (int i = 1; i <= 4; ++i) {
    const std::string r = p + ".scratch.refinenet" + std::to_string(i);
    FusionBlock b;
    b.has_residual = i != 4;
    if (b.has_residual) b.rcu1 = {Conv::load(w, r + ".resConfUnit1.conv1", 1, 1), Conv::load(w, r + ".resConfUnit1.conv2", 1, 1)};
    b.rcu2 = {Conv::load(w, r + ".resConfUnit2.conv1", 1, 1), Conv::load(w, r + ".resConfUnit2.conv2", 1, 1)};
    b.out_conv = Conv::load(w, r + ".out_conv", 1, 0);
    refinenet_.push_back(std::move(b));
  }
  output_conv1_ = Conv::load(w, p + ".scratch.output_conv1", 1, 1);
  if (!cfg.feature_only) {
    output_conv2_0_ = Conv::load(w, p + ".scratch.output_conv2.0", 1, 1);
    output_conv2_2_ = Conv::load(w, p + ".scratch.output_conv2.2", 1, 0);
  }
}

Tensor DptHead::rcu(Recorder& rec, const ResidualConvUnit& u, const TensorView& x) const {
  // ResidualConvUnit with nn.ReLU(inplace=True): the activation overwrites x, so the
  // skip connection adds relu(x), not x: conv2(relu(conv1(relu(x)))) + relu(x).
  Context& ctx = rec.ctx();
  Tensor t(ctx, x.shape, DType::F32, "dpt.rcu.relu_x"), a(ctx, x.shape, DType::F32, "dpt.rcu.conv1"),
      out(ctx, x.shape, DType::F32, "dpt.rcu.out");
  ops::unary(rec, ops::Elementwise::Relu, x, t);
  u.conv1.forward(rec, t, a, ops::Activation::Relu);
  u.conv2.forward(rec, a, out);
  ops::add(rec, out, t, out);
  rec.hold(std::move(t));
  rec.hold(std::move(a));
  return out;
}

Tensor DptHead::fusion(Recorder& rec, const FusionBlock& b, const TensorView& x, const TensorView* skip, int64_t oh,
                       int64_t ow) const {
  Context& ctx = rec.ctx();
  Tensor sum;
  TensorView cur = x;
  if (b.has_residual) {  // output = xs[0] + resConfUnit1(xs[1])
    Tensor r = rcu(rec, b.rcu1, *skip);
    sum = Tensor(ctx, x.shape, DType::F32, "dpt.fusion.sum");
    ops::add(rec, x, r, sum);
    rec.hold(std::move(r));
    cur = sum.view();
  }
  Tensor r2 = rcu(rec, b.rcu2, cur);
  Tensor up(ctx, {x.shape[0], oh, ow, x.shape[3]}, DType::F32, "dpt.fusion.up");
  ops::resize_bilinear(rec, r2, up);
  Tensor out(ctx, b.out_conv.output_shape(up.shape()), DType::F32, "dpt.fusion.out");
  b.out_conv.forward(rec, up, out);
  rec.hold(std::move(r2));
  rec.hold(std::move(up));
  if (sum.numel()) rec.hold(std::move(sum));
  return out;
}

void DptHead::add_pos_embed(Recorder& rec, const TensorView& x, int64_t W, int64_t H) {
  // _apply_pos_embed: uv grid of the feature map (width, height), aspect of the image, ×0.1.
  const int64_t h = x.shape[1], w = x.shape[2], c = x.shape[3];
  const std::string key = prefix_ + ".uv_pos@" + std::to_string(h) + "x" + std::to_string(w) + "x" + std::to_string(c) +
                          "@" + std::to_string(W) + "x" + std::to_string(H);
  if (!w_.has_cached(key)) w_.derived(key, {h, w, c}, uv_pos_embed(w, h, double(W) / double(H), c));
  ops::add(rec, x, w_.get(key), x);  // broadcast over frames
}

Tensor DptHead::chunk_forward(Recorder& rec, const AggregatorOutput& agg, int64_t f0, int64_t n, int64_t H, int64_t W,
                              Capture* capture) {
  Context& ctx = rec.ctx();
  const int64_t ps = cfg_.patch_size, ph = H / ps, pw = W / ps, P = agg.tokens_per_frame, start = agg.patch_start_idx;
  const int64_t D = cfg_.dim_in;
  std::vector<Tensor> rn;
  for (int i = 0; i < 4; ++i) {
    const Tensor& entry = agg.layers.at(cfg_.intermediate_layer_idx[i]);
    // x = tokens[:, frames, patch_start_idx:] → norm → [n, ph, pw, D] (NHWC is the token order).
    Tensor x(ctx, {n, ph, pw, D}, DType::F32, "dpt.tokens");
    ops::copy_rows(rec, entry, (f0 * P + start) * D, P * D, x, 0, ph * pw * D, n, ph * pw * D);
    const TensorView nw = norm_w_->view(), nb = norm_b_->view();
    ops::layer_norm(rec, x, &nw, &nb, 1e-5f, x);
    Tensor proj(ctx, projects_[i].output_shape(x.shape()), DType::F32, "dpt.project");
    projects_[i].forward(rec, x, proj);
    if (cfg_.pos_embed) add_pos_embed(rec, proj, W, H);
    Tensor resized;
    if (i == 2) {
      resized = std::move(proj);
    } else {
      resized = Tensor(ctx, resize_[i].output_shape(proj.shape()), DType::F32, "dpt.resize");
      resize_[i].forward(rec, proj, resized);
      rec.hold(std::move(proj));
    }
    Tensor r(ctx, layer_rn_[i].output_shape(resized.shape()), DType::F32, "dpt.layer_rn");
    layer_rn_[i].forward(rec, resized, r);
    rec.hold(std::move(x));
    rec.hold(std::move(resized));
    rn.push_back(std::move(r));
  }
  rec.run();
  // refinenet4(l4, size=l3), refinenet3(out, l3, size=l2), refinenet2(out, l2, size=l1), refinenet1(out, l1) ×2.
  Tensor out = fusion(rec, refinenet_[3], rn[3], nullptr, rn[2].shape()[1], rn[2].shape()[2]);
  for (int i = 2; i >= 0; --i) {
    const TensorView skip = rn[i].view();
    const int64_t oh = i > 0 ? rn[i - 1].shape()[1] : 2 * rn[0].shape()[1];
    const int64_t ow = i > 0 ? rn[i - 1].shape()[2] : 2 * rn[0].shape()[2];
    Tensor next = fusion(rec, refinenet_[i], out, &skip, oh, ow);
    rec.hold(std::move(out));
    out = std::move(next);
    rec.run();
  }
  Tensor fused(ctx, output_conv1_.output_shape(out.shape()), DType::F32, "dpt.output_conv1");
  output_conv1_.forward(rec, out, fused);
  rec.hold(std::move(out));
  rn.clear();  // every dispatch reading them has run
  if (capture) capture->keep(rec, prefix_ + ".fused_output_conv1@" + std::to_string(f0), fused, fused.shape());

  const int64_t oh = ph * ps / cfg_.down_ratio, ow = pw * ps / cfg_.down_ratio;
  Tensor full(ctx, {n, oh, ow, fused.shape()[3]}, DType::F32, "dpt.full_res");
  ops::resize_bilinear(rec, fused, full);
  if (cfg_.pos_embed) add_pos_embed(rec, full, W, H);
  rec.hold(std::move(fused));
  if (cfg_.feature_only) {
    rec.run();
    return full;
  }
  Tensor mid(ctx, output_conv2_0_.output_shape(full.shape()), DType::F32, "dpt.output_conv2.0");
  output_conv2_0_.forward(rec, full, mid, ops::Activation::Relu);
  Tensor raw(ctx, output_conv2_2_.output_shape(mid.shape()), DType::F32, "dpt.output_conv2.2");
  output_conv2_2_.forward(rec, mid, raw);
  rec.hold(std::move(full));
  rec.hold(std::move(mid));
  rec.run();
  return raw;
}

DptOutputs DptHead::forward(Recorder& rec, const AggregatorOutput& agg, int64_t S, int64_t H, int64_t W, Capture* capture) {
  Context& ctx = rec.ctx();
  DptOutputs out;
  int64_t chunk = cfg_.frames_chunk_size > 0 ? cfg_.frames_chunk_size : S;
  // The official chunk (8 frames) does not always fit: at 518×392 one frame of a 1B DPT head
  // peaks near 250 MB. Frame 0 runs alone and measures that; the other chunks are sized to what
  // the device budget has left. Frames are independent, so the result does not depend on it.
  // (With a capture — tests, debugging — the official chunks are kept: captures are keyed by chunk.)
  bool measure_frames = !capture && chunk > 1 && S > 1;
  for (int64_t f0 = 0; f0 < S;) {
    const int64_t n = measure_frames ? 1 : std::min(chunk, S - f0);
    Allocator& alloc = ctx.allocator();
    const uint64_t before = alloc.stats().in_use;
    alloc.begin_window();
    const int64_t first = f0;
    f0 += n;
    Tensor raw = chunk_forward(rec, agg, first, n, H, W, capture);
    if (measure_frames) {
      const MemoryStats& m = alloc.stats();
      const uint64_t per_frame = std::max<uint64_t>(1, m.window_peak - before);
      const uint64_t left = m.budget > m.in_use ? m.budget - m.in_use : 0;
      chunk = std::clamp<int64_t>(int64_t(double(left) * 0.75 / double(per_frame)), 1, chunk);
      measure_frames = false;
    }
    const auto v = raw.to_host(ctx);  // NHWC [n, H', W', channels]
    const int64_t C = raw.shape()[3], pixels = n * raw.shape()[1] * raw.shape()[2];
    if (capture) capture->put_host(prefix_ + ".raw@" + std::to_string(first), raw.shape(), v);
    if (cfg_.feature_only) {
      out.preds.insert(out.preds.end(), v.begin(), v.end());
      out.preds_shape = {S, raw.shape()[1], raw.shape()[2], C};
      continue;
    }
    // activate_head: value channels [:-1] through `activation`, the last through conf_activation.
    for (int64_t p = 0; p < pixels; ++p) {
      for (int64_t c = 0; c + 1 < C; ++c) out.preds.push_back(apply_activation(v[p * C + c], cfg_.activation));
      out.conf.push_back(apply_activation(v[p * C + C - 1], cfg_.conf_activation));
    }
    out.preds_shape = {S, raw.shape()[1], raw.shape()[2], C - 1};
    out.conf_shape = {S, raw.shape()[1], raw.shape()[2]};
    throw_if_stopped(prefix_ + " " + std::to_string(f0) + "/" + std::to_string(S) + " frames");
  }
  return out;
}

}  // namespace vge::model
