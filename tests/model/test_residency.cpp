// `--weights-residency auto` (model/residency.h): the decision on synthetic figures (fits, does
// not fit, the boundary, the README's VGGT-1B figures), then the dry run on the tiny fixture
// model: it picks resident, its weight bytes are what a resident run holds, and a resident run
// with the DPT heads at their one-frame floor stays within the estimate.
#include <gtest/gtest.h>

#include "model/residency.h"
#include "model/tiny_a_fixture.h"
#include "model/vggt.h"

namespace vge::test {
namespace {

constexpr uint64_t MiB = 1ull << 20, GiB = 1ull << 30;

TEST(ResidencyDecision, FitsDoesNotFitAndBoundary) {
  const uint64_t budget = 2 * GiB, margin = model::residency_margin(budget);
  EXPECT_EQ(margin, 128 * MiB);
  auto fits = model::decide_residency(500 * MiB, 600 * MiB, 0, budget, margin);
  EXPECT_FALSE(fits.stream);
  EXPECT_EQ(fits.needed(), 1228 * MiB);
  EXPECT_NE(fits.reason.find("resident"), std::string::npos) << fits.reason;
  EXPECT_NE(fits.reason.find("<= budget 2.00 GiB"), std::string::npos) << fits.reason;

  auto too_big = model::decide_residency(1500 * MiB, 600 * MiB, 0, budget, margin);
  EXPECT_TRUE(too_big.stream);
  EXPECT_NE(too_big.reason.find("streamed per module"), std::string::npos) << too_big.reason;

  // Exactly the budget still fits; one byte more does not. Memory already in use counts.
  const uint64_t act = budget - margin - 1 * GiB;
  EXPECT_FALSE(model::decide_residency(1 * GiB, act, 0, budget, margin).stream);
  EXPECT_TRUE(model::decide_residency(1 * GiB, act + 1, 0, budget, margin).stream);
  EXPECT_TRUE(model::decide_residency(1 * GiB, act, 1, budget, margin).stream);
  EXPECT_FALSE(model::decide_residency(1 * GiB, act - MiB, MiB, budget, margin).stream);
}

TEST(ResidencyDecision, MarginCoversBlockRounding) {
  EXPECT_EQ(model::residency_margin(2 * GiB, 10 * MiB), 128 * MiB);
  EXPECT_EQ(model::residency_margin(2 * GiB, 300 * MiB), 300 * MiB);
  EXPECT_EQ(model::residency_margin(512 * MiB), 32 * MiB);
}

// README figures, VGGT-1B at S = 10, 518×392 on lavapipe's 2 GiB heap: int4 resident peaked at
// 1.58 GiB with 0.68 GB of weights, so the forward pass took ~0.95 GiB besides them. With that
// figure int8 (1.21 GB of weights) must stream — resident ran out at 1.95 GiB — and int4 stays
// resident; fp32 (5.03 GB) streams on the weights alone.
TEST(ResidencyDecision, Vggt1bReadmeFigures) {
  const uint64_t budget = 2 * GiB, margin = model::residency_margin(budget);
  const uint64_t act = uint64_t(1.58 * GiB) - 680000000ull;
  EXPECT_TRUE(model::decide_residency(1210000000ull, act, 0, budget, margin).stream) << "int8";
  EXPECT_FALSE(model::decide_residency(680000000ull, act, 0, budget, margin).stream) << "int4";
  EXPECT_TRUE(model::decide_residency(5030000000ull, 0, 0, budget, margin).stream) << "fp32";
}

model::HeadSet all_heads() { return model::HeadSet::all(); }

TEST(ResidencyDryRun, TinyModelFitsAndPicksResident) {
  Context& ctx = context();
  auto& fx = tiny_a();
  const Shape s = fx.inputs.info("images").shape;  // [S, 3, H, W]
  const int64_t S = s[0], H = s[2], W = s[3];
  const int64_t N = fx.inputs.info("query_points").shape[0];
  model::Weights weights(ctx, fx.weights);
  const uint64_t before = ctx.allocator().stats().in_use;
  const auto d = model::apply_residency("auto", weights, fx.cfg, all_heads(), S, H, W, N);
  std::printf("[residency] %s\n", d.reason.c_str());
  EXPECT_TRUE(d.measured);
  EXPECT_FALSE(d.stream) << d.reason;
  EXPECT_FALSE(weights.streaming());
  EXPECT_GT(d.weight_bytes, 0u);
  EXPECT_GT(d.activation_peak, 0u);
  // The first dry run of a process also creates the compute pipelines (which the real run then
  // finds made); a second one is the dry run's own cost.
  const auto again = model::choose_residency(weights, fx.cfg, all_heads(), S, H, W, N);
  std::printf("[residency] dry run %.3f s (first, with pipeline creation %.3f s)\n", again.seconds, d.seconds);
  EXPECT_LT(again.seconds, 2.0) << "the dry run must be cheap";
  EXPECT_EQ(again.needed(), d.needed());
  EXPECT_EQ(ctx.allocator().stats().in_use, before) << "the dry run must free everything";
  EXPECT_EQ(weights.device_bytes(), 0u) << "the dry run must not load the real weights";

  // A real resident run of the same workload, DPT heads one frame per chunk (the floor the
  // dry run measured): it holds exactly the estimated weights and stays within the estimate.
  model::VggtConfig cfg = fx.cfg;
  cfg.depth_head.frames_chunk_size = cfg.point_head.frames_chunk_size = cfg.track_feature_extractor.frames_chunk_size = 1;
  const auto img = fx.inputs.to_f32("images");
  ctx.allocator().reset_peak();
  {
    Tensor images = Tensor::from_host(ctx, s, img.data(), "images");
    const model::QueryPoints q = model::grid_query_points(N, W, H);
    Recorder rec(ctx);
    model::Vggt(weights, cfg, all_heads()).forward(rec, images, nullptr, {}, &q);
  }
  EXPECT_EQ(weights.device_bytes(), d.weight_bytes) << "placeholders must be the real tensors' sizes";
  const uint64_t real_peak = ctx.allocator().stats().peak_in_use - before;
  EXPECT_LE(real_peak, d.weight_bytes + d.activation_peak);
  std::printf("[residency] resident run peak %s, estimate %s\n", format_bytes(real_peak).c_str(),
              format_bytes(d.weight_bytes + d.activation_peak).c_str());
}

TEST(ResidencyDryRun, ExplicitChoicesAreKept) {
  Context& ctx = context();
  auto& fx = tiny_a();
  model::Weights weights(ctx, fx.weights);
  auto d = model::apply_residency("stream", weights, fx.cfg, all_heads(), 1, 42, 56);
  EXPECT_TRUE(d.stream);
  EXPECT_TRUE(weights.streaming());
  EXPECT_FALSE(d.measured);
  d = model::apply_residency("resident", weights, fx.cfg, all_heads(), 1, 42, 56);
  EXPECT_FALSE(weights.streaming());
  EXPECT_THROW(model::apply_residency("sometimes", weights, fx.cfg, all_heads(), 1, 42, 56), Error);
}

}  // namespace
}  // namespace vge::test
