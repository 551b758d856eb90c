#include "model/heads/track_modules/base_track_predictor.h"

#include <algorithm>

#include "model/heads/track_modules/utils.h"
#include "ops/copy_rows.h"
#include "ops/corr_sample.h"
#include "ops/elementwise.h"
#include "ops/sample_points_bilinear.h"
#include "runtime/vk_check.h"

namespace vge::model::track {

namespace {
constexpr float kNormEps = 1e-5f;  // nn.LayerNorm and nn.GroupNorm defaults
}

BaseTrackerPredictor::BaseTrackerPredictor(Weights& w, const std::string& p, const TrackerConfig& cfg)
    : cfg_(cfg), updateformer_(w, p + ".updateformer", cfg) {
  const int64_t C = cfg.latent_dim;
  fmap_norm_ = LayerNorm::load(w, p + ".fmap_norm", kNormEps);
  // nn.GroupNorm(1, C) on [rows, C]: per-row statistics over C, per-channel affine — a LayerNorm.
  ffeat_norm_ = LayerNorm::load(w, p + ".ffeat_norm", kNormEps);
  corr_mlp_ = Mlp::load(w, p + ".corr_mlp");
  ffeat_updater_ = Linear::load(w, p + ".ffeat_updater.0");
  vis_predictor_ = Linear::load(w, p + ".vis_predictor.0");
  if (cfg.predict_conf) conf_predictor_ = Linear::load(w, p + ".conf_predictor.0");
  const std::string qn = p + ".query_ref_token";
  if (w.shape(qn) != Shape({1, 2, cfg.transformer_dim()}))
    throw Error(w.file().path().string() + ": " + qn + ": got " + shape_string(w.shape(qn)) + ", expected " +
                shape_string({1, 2, cfg.transformer_dim()}));
  query_ref_token_ = w.host(qn);
  if (corr_mlp_.fc1.in != cfg.corr_dim() || corr_mlp_.fc2.out != C || ffeat_updater_.in != C)
    throw Error(w.file().path().string() + ": " + p + ": corr_mlp/ffeat_updater shapes do not match the config");
}

TrackerOutputs BaseTrackerPredictor::forward(Recorder& rec, const TensorView& fmaps, const std::vector<float>& query_points,
                                             int64_t iters) {
  Context& ctx = rec.ctx();
  const int64_t C = cfg_.latent_dim, D = cfg_.transformer_dim();
  if (fmaps.shape.size() != 4 || fmaps.shape[3] != C)
    throw Error("BaseTrackerPredictor: fmaps must be [S, H, W, " + std::to_string(C) + "], got " + shape_string(fmaps.shape));
  if (query_points.size() % 2 != 0) throw Error("BaseTrackerPredictor: query_points must be [N, 2]");
  const int64_t S = fmaps.shape[0], HH = fmaps.shape[1], WW = fmaps.shape[2], N = int64_t(query_points.size()) / 2,
                P = N * S;
  TrackerOutputs out;
  if (N == 0) {
    out.coord_preds.assign(size_t(iters), {});
    return out;
  }

  // fmaps = fmap_norm(fmaps) over channels (NHWC rows), in place.
  const TensorView rows = fmaps.reshaped({S * HH * WW, C});
  fmap_norm_.forward(rec, rows, rows);

  // Coordinates in feature-map pixels, track-major [N, S, 2], initialised to the queries.
  const float stride = float(cfg_.stride);
  std::vector<float> query(query_points.size()), coords(size_t(P * 2));
  for (size_t i = 0; i < query.size(); ++i) query[i] = query_points[i] / stride;
  for (int64_t n = 0; n < N; ++n)
    for (int64_t s = 0; s < S; ++s) {
      coords[size_t((n * S + s) * 2)] = query[size_t(2 * n)];
      coords[size_t((n * S + s) * 2 + 1)] = query[size_t(2 * n + 1)];
    }

  // track_feats = sample_features4d(fmaps[:, 0], queries) (border padding), repeated over frames:
  // sampling at every (n, s) with frames = 1 reads frame 0 for all of them.
  Tensor coords_dev = Tensor::from_host(ctx, {P, 2}, coords.data(), "tracker.coords");
  Tensor track_feats(ctx, {P, C}, DType::F32, "tracker.track_feats");
  ops::sample_points_bilinear(rec, fmaps, 1, coords_dev, ops::Padding::Border, track_feats);

  CorrBlock corr(rec, fmaps, cfg_.corr_levels, cfg_.corr_radius);

  // Constant over iterations: the pos embed sampled at the queries (sample_features4d of
  // get_2d_sincos_pos_embed, border padding) and the query_ref_token (frame 0: token 0, others: token 1).
  const auto pos = sampled_sincos_pos_embed(query, D, HH, WW);  // [N, D]
  std::vector<float> pos_rows(size_t(P * D)), ref_rows(size_t(S * D));
  for (int64_t n = 0; n < N; ++n)
    for (int64_t s = 0; s < S; ++s) std::copy_n(pos.begin() + n * D, D, pos_rows.begin() + (n * S + s) * D);
  for (int64_t s = 0; s < S; ++s) std::copy_n(query_ref_token_.begin() + (s == 0 ? 0 : D), D, ref_rows.begin() + s * D);
  Tensor pos_dev = Tensor::from_host(ctx, {P, D}, pos_rows.data(), "tracker.pos_embed");
  Tensor ref_dev = Tensor::from_host(ctx, {S * D}, ref_rows.data(), "tracker.query_ref_token");

  Tensor fcorrs(ctx, {P, corr.out_dim()}, DType::F32, "tracker.fcorrs");
  Tensor corr_hidden(ctx, {P, corr_mlp_.fc1.out}, DType::F32, "tracker.corr_mlp.hidden");
  Tensor corr_emb(ctx, {P, C}, DType::F32, "tracker.corr_emb");
  Tensor x(ctx, {P, D}, DType::F32, "tracker.transformer_input");
  Tensor delta(ctx, {P, updateformer_.output_dim()}, DType::F32, "tracker.delta");
  Tensor delta_feats(ctx, {P, C}, DType::F32, "tracker.delta_feats");
  const int64_t flow_cols = C + 4;  // get_2d_embedding(flows, C/2): C values, then flows/max_scale twice
  std::vector<float> x_host(size_t(P * D), 0.f), flows(size_t(P * 2));

  for (int64_t it = 0; it < iters; ++it) {
    if (it > 0) coords_dev.upload(ctx, coords.data(), coords.size() * sizeof(float));
    corr.corr_sample(rec, track_feats, coords_dev, fcorrs);
    corr_mlp_.fc1.forward(rec, fcorrs, corr_hidden, ops::Activation::Gelu);
    corr_mlp_.fc2.forward(rec, corr_hidden, corr_emb);

    // flows = coords - coords[:, 0] and their embedding: host glue (P·(C+4) values) whose sin
    // arguments must round as the reference's fp32 products.
    for (int64_t n = 0; n < N; ++n)
      for (int64_t s = 0; s < S; ++s)
        for (int a = 0; a < 2; ++a)
          flows[size_t((n * S + s) * 2 + a)] = coords[size_t((n * S + s) * 2 + a)] - coords[size_t(n * S * 2 + a)];
    const auto emb = get_2d_embedding(flows, C / 2);  // [P, C]
    const float max_scale = float(cfg_.max_scale);
    for (int64_t p = 0; p < P; ++p) {
      float* row = x_host.data() + p * D;
      std::copy_n(emb.begin() + p * C, C, row);
      for (int r = 0; r < 2; ++r) {
        row[C + 2 * r] = flows[size_t(2 * p)] / max_scale;
        row[C + 2 * r + 1] = flows[size_t(2 * p + 1)] / max_scale;
      }
    }
    // transformer_input = cat([flows_emb, corr_mlp(fcorrs), track_feats]) + pos embed + query_ref_token.
    x.upload(ctx, x_host.data(), x_host.size() * sizeof(float));
    ops::copy_rows(rec, corr_emb, 0, C, x, flow_cols, D, P, C);
    ops::copy_rows(rec, track_feats, 0, C, x, flow_cols + C, D, P, C);
    ops::add(rec, x, pos_dev, x);
    ops::add(rec, x.view().reshaped({N, S * D}), ref_dev, x.view().reshaped({N, S * D}));

    updateformer_.forward(rec, x, N, S, delta);  // runs the recorded work

    // track_feats = ffeat_updater(ffeat_norm(delta[:, 2:])) + track_feats.
    ops::copy_rows(rec, delta, 2, updateformer_.output_dim(), delta_feats, 0, C, P, C);
    ffeat_norm_.forward(rec, delta_feats, delta_feats);
    {
      const TensorView b = ffeat_updater_.bias->view(), tf = track_feats.view();
      ops::LinearEpilogue epi(ops::Activation::Gelu);
      epi.residual = &tf;
      ops::linear(rec, delta_feats, *ffeat_updater_.weight, &b, tf, epi);
    }
    rec.run();

    // coords += delta[:, :2]; frame 0 stays the query.
    const auto d = delta.to_host(ctx);
    const int64_t od = updateformer_.output_dim();
    for (int64_t n = 0; n < N; ++n)
      for (int64_t s = 1; s < S; ++s)
        for (int a = 0; a < 2; ++a) coords[size_t((n * S + s) * 2 + a)] += d[size_t((n * S + s) * od + a)];
    std::vector<float> pred(size_t(P * 2));  // [S, N, 2] in image pixels
    for (int64_t n = 0; n < N; ++n)
      for (int64_t s = 0; s < S; ++s)
        for (int a = 0; a < 2; ++a) pred[size_t((s * N + n) * 2 + a)] = coords[size_t((n * S + s) * 2 + a)] * stride;
    out.coord_preds.push_back(std::move(pred));
  }

  // vis / conf = sigmoid(Linear(C, 1)(track_feats)).
  auto score = [&](const Linear& head) {
    Tensor logits(ctx, {P, 1}, DType::F32, "tracker.score");
    head.forward(rec, track_feats, logits);
    ops::unary(rec, ops::Elementwise::Sigmoid, logits, logits);
    rec.run();
    const auto v = logits.to_host(ctx);
    std::vector<float> sn(static_cast<size_t>(P));
    for (int64_t n = 0; n < N; ++n)
      for (int64_t s = 0; s < S; ++s) sn[size_t(s * N + n)] = v[size_t(n * S + s)];
    return sn;
  };
  out.vis = score(vis_predictor_);
  if (cfg_.predict_conf) out.conf = score(conf_predictor_);
  return out;
}

}  // namespace vge::model::track
