// The fused correlation lookup (shaders/corr_sample.comp) vs "full correlation volume, then
// zero-padded grid_sample" (the official CorrBlock), with points inside, on the edge and far outside.
#include <gtest/gtest.h>

#include "ops/corr_sample.h"
#include "ops/ref/reference.h"
#include "sample_coords.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

struct CorrCase {
  int64_t S, N, H, W, C, radius;
  float level_scale;
};

TEST(CorrSample, MatchesFullVolumeThenGridSample) {
  Context& ctx = context();
  for (CorrCase c : {CorrCase{3, 5, 21, 28, 16, 2, 1.f}, CorrCase{3, 5, 10, 14, 16, 2, 0.5f},
                     CorrCase{2, 7, 5, 7, 13, 2, 0.25f}, CorrCase{1, 3, 9, 11, 4, 4, 1.f},
                     CorrCase{2, 1, 2, 3, 6, 1, 0.125f}, CorrCase{2, 3, 1, 2, 5, 4, 0.015625f},
                     CorrCase{1, 4, 3, 1, 8, 2, 0.25f}, CorrCase{2, 2, 1, 1, 4, 1, 0.5f},
                     // 17 frames of 131x129x128: the pyramid level (147 MiB) spans two bindings
                     CorrCase{17, 2, 131, 129, 128, 3, 1.f}}) {
    const std::string what = std::to_string(c.S) + "x" + std::to_string(c.N) + " " + std::to_string(c.H) + "x" +
                             std::to_string(c.W) + " C" + std::to_string(c.C) + " r" + std::to_string(c.radius);
    const uint32_t seed = test_seed() + uint32_t(c.H * 31 + c.W);
    auto fm = random_floats(size_t(c.S * c.C * c.H * c.W), seed);
    auto fmh = ref::nchw_to_nhwc(fm, c.S, c.C, c.H, c.W);
    // Official layouts: targets [S, N, C], coords [S, N, 2] (level-0 pixels, scaled by level_scale).
    auto targets = random_floats(size_t(c.S * c.N * c.C), seed + 1);
    auto coords = random_coords(c.S * c.N, int64_t(c.H / c.level_scale), int64_t(c.W / c.level_scale),
                                3.f / c.level_scale, seed + 2);
    coords[0] = 0.f, coords[1] = 0.f;  // an exact pixel centre
    // The op's track-major points p = n*S + s.
    const int64_t P = c.S * c.N, side = 2 * c.radius + 1, R = side * side, offset = 3, stride = R + 5;
    std::vector<float> feats(size_t(P * c.C)), pts(size_t(P * 2));
    for (int64_t s = 0; s < c.S; ++s)
      for (int64_t n = 0; n < c.N; ++n) {
        const int64_t p = n * c.S + s, o = s * c.N + n;
        std::copy_n(targets.begin() + o * c.C, c.C, feats.begin() + p * c.C);
        pts[2 * p] = coords[2 * o], pts[2 * p + 1] = coords[2 * o + 1];
      }
    GuardedTensor tf(ctx, {c.S, c.H, c.W, c.C}, &fmh), tt(ctx, {P, c.C}, &feats), tc(ctx, {P, 2}, &pts),
        to(ctx, {P, stride});
    Recorder rec(ctx);
    ops::corr_sample(rec, tf, tt, tc, c.level_scale, c.radius, to, offset);
    rec.run();
    const auto got_all = to.to_host();
    const auto want = ref::corr_sample_level(fm, c.S, c.C, c.H, c.W, targets, coords, c.N, c.level_scale, c.radius);
    std::vector<float> got(want.size());
    for (int64_t s = 0; s < c.S; ++s)
      for (int64_t n = 0; n < c.N; ++n)
        for (int64_t k = 0; k < R; ++k) got[size_t((s * c.N + n) * R + k)] = got_all[size_t((n * c.S + s) * stride + offset + k)];
    expect_close(got, want, 1e-5, 1e-10, what);
    EXPECT_EQ(to.corrupted_guards(), 0u) << what;
  }
}

TEST(CorrSample, RejectsBadShapes) {
  Context& ctx = context();
  Tensor fm(ctx, {2, 4, 4, 8}, DType::F32, "fm"), feats(ctx, {6, 8}, DType::F32, "f"), coords(ctx, {6, 2}, DType::F32, "c"),
      out(ctx, {6, 25}, DType::F32, "o"), empty(ctx, {2, 0, 4, 8}, DType::F32, "s");
  Recorder rec(ctx);
  EXPECT_THROW(ops::corr_sample(rec, fm, feats, coords, 1.f, 2, out, 1), Error);     // no room at column 1
  EXPECT_THROW(ops::corr_sample(rec, empty, feats, coords, 1.f, 2, out, 0), Error);  // empty level
  EXPECT_THROW(ops::corr_sample(rec, fm, feats, out, 1.f, 2, out, 0), Error);        // coords not [P, 2]
}

}  // namespace
}  // namespace vge::test
