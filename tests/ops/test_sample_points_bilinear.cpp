// The tracker's sample_features4d (shaders/sample_points_bilinear.comp) vs the official
// bilinear_sampler with border and zero padding, points inside, on the edge and far outside the map.
#include <gtest/gtest.h>

#include "ops/ref/reference.h"
#include "ops/sample_points_bilinear.h"
#include "sample_coords.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(SamplePointsBilinear, BorderAndZeroPadding) {
  Context& ctx = context();
  const int64_t F = 2, H = 7, W = 9, C = 5, P = 37;
  auto x = random_floats(size_t(F * C * H * W), test_seed());
  auto xh = ref::nchw_to_nhwc(x, F, C, H, W);
  auto pts = random_coords(P, H, W, 2.5f, test_seed() + 1);
  pts[0] = 0.f, pts[1] = 0.f, pts[2] = float(W - 1), pts[3] = float(H - 1);  // the corners exactly
  GuardedTensor tx(ctx, {F, H, W, C}, &xh), tp(ctx, {P, 2}, &pts), ty(ctx, {P, C});
  for (bool border : {true, false}) {
    // frames = F: point p reads frame p % F (reference: per-frame batches of the points).
    Recorder rec(ctx);
    ops::sample_points_bilinear(rec, tx, F, tp, border ? ops::Padding::Border : ops::Padding::Zeros, ty);
    rec.run();
    const auto got = ty.to_host();
    std::vector<float> want(size_t(P * C));
    for (int64_t f = 0; f < F; ++f) {
      std::vector<float> fp;
      std::vector<int64_t> idx;
      for (int64_t p = f; p < P; p += F) idx.push_back(p), fp.push_back(pts[2 * p]), fp.push_back(pts[2 * p + 1]);
      const auto v = ref::bilinear_sampler_nchw(std::span(x).subspan(size_t(f * C * H * W), size_t(C * H * W)), 1, C,
                                                H, W, fp, int64_t(idx.size()), border);
      for (size_t r = 0; r < idx.size(); ++r)
        for (int64_t c = 0; c < C; ++c) want[size_t(idx[r] * C + c)] = v[size_t(c) * idx.size() + r];
    }
    expect_close(got, want, 1e-5, 1e-10, border ? "border" : "zeros");
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

}  // namespace
}  // namespace vge::test
