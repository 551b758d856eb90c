// The track head against the golden fixture tiny-a (official PyTorch VGGT, random weights,
// S=3 frames of 42×56, N=5 queries): the DPT feature maps, each of the 4 tracker iterations,
// vis and conf. Tolerances (tests/data/golden/tiny-a/README.md): feature maps as the other DPT
// outputs (max abs error within 10× the fp32-vs-fp64 floor of the max |value|, floor 1e-5);
// track coordinates 1e-2 px; vis / conf 1e-2 of the max |value| (the tracker amplifies fp32 noise).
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

struct Errors {
  double max_abs = 0, max_ref = 0;
  size_t non_finite = 0;
};

Errors measure(const std::vector<float>& got, const std::vector<float>& want) {
  Errors e;
  for (size_t i = 0; i < want.size(); ++i) {
    if (!std::isfinite(got[i])) ++e.non_finite;
    e.max_abs = std::max(e.max_abs, double(std::fabs(got[i] - want[i])));
    e.max_ref = std::max(e.max_ref, double(std::fabs(want[i])));
  }
  return e;
}

// Absolute bound (pixels) for coordinates.
void expect_abs(const std::vector<float>& got, const std::vector<float>& want, double tol, const std::string& name) {
  ASSERT_EQ(got.size(), want.size()) << name;
  const Errors e = measure(got, want);
  EXPECT_EQ(e.non_finite, 0u) << name;
  EXPECT_LE(e.max_abs, tol) << name << " (max |ref| " << e.max_ref << ")";
  std::printf("[fixture] %-36s max abs err %.3e px (tol %.1e px, max |ref| %.2f)\n", name.c_str(), e.max_abs, tol, e.max_ref);
}

// Bound relative to the reference's max |value|.
void expect_rel(const std::vector<float>& got, const std::vector<float>& want, double tol, const std::string& name) {
  ASSERT_EQ(got.size(), want.size()) << name;
  const Errors e = measure(got, want);
  const double rel = e.max_abs / e.max_ref;
  EXPECT_EQ(e.non_finite, 0u) << name;
  EXPECT_LE(rel, tol) << name << ": max abs error " << e.max_abs << " (max |ref| " << e.max_ref << ")";
  std::printf("[fixture] %-36s rel err %.3e (max abs %.3e, tol %.1e)\n", name.c_str(), rel, e.max_abs, tol);
}

class TinyATrack : public TinyASuite<TinyATrack> {
 public:
  static model::HeadSet heads() { return {false, false, false, true}; }
};

TEST_F(TinyATrack, FeatureMaps) {
  // NHWC [S, H/2, W/2, C] → the fixture's [B, S, C, H/2, W/2].
  const Tensor& t = capture_->tensors().at("track_head.feature_extractor.raw@0");
  const auto v = t.to_host(context());
  const auto& s = t.shape();
  std::vector<float> nchw(v.size());
  for (int64_t f = 0; f < s[0]; ++f)
    for (int64_t c = 0; c < s[3]; ++c)
      for (int64_t i = 0; i < s[1] * s[2]; ++i) nchw[(f * s[3] + c) * s[1] * s[2] + i] = v[(f * s[1] * s[2] + i) * s[3] + c];
  expect_rel(nchw, fixture().outputs.to_f32("inter.track_head.feature_maps"), std::max(10 * 5.76e-07, 1e-5),
             "inter.track_head.feature_maps");
}

TEST_F(TinyATrack, EveryTrackerIteration) {
  const auto want = fixture().outputs.to_f32("track_list");  // [4, 1, S, N, 2]
  ASSERT_EQ(out_.track_list.size(), 4u);
  const size_t per = want.size() / 4;
  for (size_t i = 0; i < 4; ++i) {
    const std::vector<float> wi(want.begin() + i * per, want.begin() + (i + 1) * per);
    expect_abs(out_.track_list[i], wi, 1e-2, "track_list[" + std::to_string(i) + "]");
  }
  expect_abs(out_.track, fixture().outputs.to_f32("track"), 1e-2, "track");
}

TEST_F(TinyATrack, VisibilityAndConfidence) {
  expect_rel(out_.vis, fixture().outputs.to_f32("vis"), 1e-2, "vis");
  expect_rel(out_.conf, fixture().outputs.to_f32("conf"), 1e-2, "conf");
}

TEST_F(TinyATrack, BadQueryPointsShapeIsAClearError) {
  const model::HeadSet heads{false, false, false, true};
  model::Vggt vggt(*weights_, fixture().cfg, heads);
  Recorder rec(context());
  const model::QueryPoints bad{{5, 3}, std::vector<float>(15, 1.f)};
  try {
    vggt.forward(rec, *images_, nullptr, {}, &bad);
    ADD_FAILURE() << "a [5, 3] query was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("query_points must be [N, 2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vggt.forward(rec, *images_), Error);  // track requested, no queries
}

}  // namespace
}  // namespace vge::test
