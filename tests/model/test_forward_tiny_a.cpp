// The forward pass against the golden fixture tiny-a (official PyTorch VGGT,
// random weights, S=3 frames of 42×56): every intermediate the fixture records
// for the implemented modules, then the camera head's outputs.
//
// Tolerance (tests/data/golden/tiny-a/README.md): max |ours - official| relative to
// the tensor's max |value| within 10× the fixture's own fp32-vs-fp64 noise floor
// (its "rel. to max abs" column), with a floor of 1e-5.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "io/safetensors.h"
#include "model/config.h"
#include "model/vggt.h"
#include "model/tiny_a_fixture.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TinyAFiles& fixture() { return tiny_a(); }

// The fixture's fp32-vs-fp64 relative noise floor per tensor (README table).
double noise_floor(const std::string& name) {
  static const std::map<std::string, double> floors = {
      {"inter.dino.patch_embed_conv_tokens", 8.21e-07}, {"inter.dino.pos_embed_interpolated", 0},
      {"inter.dino.x_prenorm", 7.15e-07},              {"inter.dino.x_norm_clstoken", 5.04e-07},
      {"inter.dino.x_norm_regtokens", 3.65e-07},       {"inter.dino.x_norm_patchtokens", 6.57e-07},
      {"inter.aggregator.tokens.00", 6.65e-07},        {"inter.aggregator.tokens.01", 6.94e-07},
      {"inter.aggregator.tokens.02", 7.09e-07},        {"inter.aggregator.tokens.03", 6.71e-07},
      {"pose_enc", 4.84e-07},                          {"pose_enc_list", 4.84e-07},
      {"inter.depth_head.fused_output_conv1", 6.35e-07}, {"inter.depth_head.raw_output_conv2", 3.13e-07},
      {"inter.point_head.fused_output_conv1", 5.95e-07}, {"inter.point_head.raw_output_conv2", 2.71e-07},
      {"depth", 9.27e-08}, {"depth_conf", 9.58e-08}, {"world_points", 2.65e-07}, {"world_points_conf", 9.03e-08},
  };
  return floors.at(name);
}

void expect_matches_fixture(const std::vector<float>& got, const std::string& name) {
  const auto want = fixture().outputs.to_f32(name);
  ASSERT_EQ(got.size(), want.size()) << name;
  double max_abs = 0, max_ref = 0;
  size_t bad = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    if (!std::isfinite(got[i])) ++bad;
    max_abs = std::max(max_abs, double(std::fabs(got[i] - want[i])));
    max_ref = std::max(max_ref, double(std::fabs(want[i])));
  }
  const double rel = max_abs / max_ref, tol = std::max(10 * noise_floor(name), 1e-5);
  EXPECT_EQ(bad, 0u) << name << ": non-finite values";
  EXPECT_LE(rel, tol) << name << ": max abs error " << max_abs << " (max |ref| " << max_ref << ")";
  std::printf("[fixture] %-40s rel err %.2e (tol %.1e)\n", name.c_str(), rel, tol);
}

// Rows [first, first+count) of each frame of [F, T, C].
std::vector<float> frame_rows(const std::vector<float>& x, int64_t F, int64_t T, int64_t C, int64_t first, int64_t count) {
  std::vector<float> out;
  for (int64_t f = 0; f < F; ++f)
    out.insert(out.end(), x.begin() + (f * T + first) * C, x.begin() + (f * T + first + count) * C);
  return out;
}

class TinyA : public TinyASuite<TinyA> {
 public:
  static model::HeadSet heads() {
    model::HeadSet h = model::HeadSet::all();
    h.track = false;
    return h;
  }
};

TEST_F(TinyA, DinoPatchEmbedAndPosEmbed) {
  expect_matches_fixture(capture_->host("inter.dino.patch_embed_conv_tokens"), "inter.dino.patch_embed_conv_tokens");
  expect_matches_fixture(capture_->host("inter.dino.pos_embed_interpolated"), "inter.dino.pos_embed_interpolated");
}

TEST_F(TinyA, DinoBlocksAndFinalNorm) {
  const auto& d = fixture().cfg.dino;
  const int64_t F = 3, R = d.num_register_tokens, T = 1 + R + 12, C = d.embed_dim;
  expect_matches_fixture(capture_->host("inter.dino.x_prenorm"), "inter.dino.x_prenorm");
  const auto xn = capture_->host("dino.x_norm");
  expect_matches_fixture(frame_rows(xn, F, T, C, 0, 1), "inter.dino.x_norm_clstoken");
  expect_matches_fixture(frame_rows(xn, F, T, C, 1, R), "inter.dino.x_norm_regtokens");
  expect_matches_fixture(frame_rows(xn, F, T, C, 1 + R, T - 1 - R), "inter.dino.x_norm_patchtokens");
}

TEST_F(TinyA, AggregatorTokensEveryLayer) {
  for (int i = 0; i < 4; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "inter.aggregator.tokens.%02d", i);
    expect_matches_fixture(capture_->host(name), name);
  }
}

TEST_F(TinyA, CameraHeadPoseEncodings) {
  std::vector<float> all;
  for (auto& it : out_.pose_enc_list) all.insert(all.end(), it.begin(), it.end());
  expect_matches_fixture(all, "pose_enc_list");
  expect_matches_fixture(out_.pose_enc, "pose_enc");
}

// NHWC capture [F, H, W, C] → the fixture's NCHW.
std::vector<float> nchw(const model::Capture& cap, const std::string& name) {
  const Tensor& t = cap.tensors().at(name);
  const auto v = t.to_host(context());
  const auto& s = t.shape();
  std::vector<float> out(v.size());
  for (int64_t f = 0; f < s[0]; ++f)
    for (int64_t c = 0; c < s[3]; ++c)
      for (int64_t i = 0; i < s[1] * s[2]; ++i) out[(f * s[3] + c) * s[1] * s[2] + i] = v[(f * s[1] * s[2] + i) * s[3] + c];
  return out;
}

TEST_F(TinyA, DepthHeadInternalsAndOutputs) {
  expect_matches_fixture(nchw(*capture_, "depth_head.fused_output_conv1@0"), "inter.depth_head.fused_output_conv1");
  expect_matches_fixture(nchw(*capture_, "depth_head.raw@0"), "inter.depth_head.raw_output_conv2");
  expect_matches_fixture(out_.depth, "depth");
  expect_matches_fixture(out_.depth_conf, "depth_conf");
}

TEST_F(TinyA, PointHeadInternalsAndOutputs) {
  expect_matches_fixture(nchw(*capture_, "point_head.fused_output_conv1@0"), "inter.point_head.fused_output_conv1");
  expect_matches_fixture(nchw(*capture_, "point_head.raw@0"), "inter.point_head.raw_output_conv2");
  expect_matches_fixture(out_.world_points, "world_points");
  expect_matches_fixture(out_.world_points_conf, "world_points_conf");
}

TEST_F(TinyA, StreamedWeightsGiveIdenticalOutputs) {
  // Weight streaming (upload per module, release after) must not change a single bit.
  Context& ctx = context();
  model::Weights streamed(ctx, fixture().weights);
  streamed.set_streaming(true);
  model::HeadSet heads = model::HeadSet::all();
  heads.track = false;
  model::Vggt vggt(streamed, fixture().cfg, heads);
  Recorder rec(ctx);
  const auto out = vggt.forward(rec, *images_);
  EXPECT_EQ(out.pose_enc, out_.pose_enc);
  EXPECT_EQ(out.depth, out_.depth);
  EXPECT_EQ(out.world_points_conf, out_.world_points_conf);
  EXPECT_LT(streamed.device_bytes(), weights_->device_bytes() / 4) << "streaming left the weights resident";
}

}  // namespace
}  // namespace vge::test
