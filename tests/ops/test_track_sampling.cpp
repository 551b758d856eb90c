// The tracker's sampling shaders vs the official-code CPU references (ops/ref): the
// CorrBlock pyramid (avg_pool2d 2×2, odd sizes), sample_features4d with border padding,
// and the fused correlation lookup vs "full correlation volume, then zero-padded
// grid_sample", with points inside, on the edge and far outside the map.
#include <gtest/gtest.h>

#include "ops/ref/reference.h"
#include "ops/track_sampling.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

// Coordinates spread over [-margin, size - 1 + margin] (outside points exercise the padding).
std::vector<float> random_coords(int64_t P, int64_t H, int64_t W, float margin, uint32_t seed) {
  auto u = random_floats(size_t(2 * P), seed, 0.f, 1.f);
  for (int64_t p = 0; p < P; ++p) {
    u[2 * p] = -margin + u[2 * p] * (float(W - 1) + 2 * margin);
    u[2 * p + 1] = -margin + u[2 * p + 1] * (float(H - 1) + 2 * margin);
  }
  return u;
}

TEST(AvgPool2x2Nhwc, OddSizesFloor) {
  Context& ctx = context();
  struct Case {
    int64_t F, H, W, C;
  };
  // The last: 5 frames of a 518² track feature map at stride 2 (259², 128 channels), 164 MiB in all:
  // split by frames across bindings (an odd size, so no frame starts aligned).
  for (Case c : {Case{3, 21, 28, 16}, Case{2, 5, 7, 3}, Case{1, 2, 3, 5}, Case{2, 9, 4, 33}, Case{5, 259, 259, 128}}) {
    auto x = random_floats(size_t(c.F * c.C * c.H * c.W), test_seed() + uint32_t(c.H));
    auto xh = ref::nchw_to_nhwc(x, c.F, c.C, c.H, c.W);
    GuardedTensor tx(ctx, {c.F, c.H, c.W, c.C}, &xh), ty(ctx, {c.F, c.H / 2, c.W / 2, c.C});
    Recorder rec(ctx);
    ops::avg_pool2x2_nhwc(rec, tx, ty);
    rec.run();
    const auto want = ref::avg_pool2x2_nchw(x, c.F, c.C, c.H, c.W);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), c.F, c.H / 2, c.W / 2, c.C), want, 1e-6, 1e-12,
                 std::to_string(c.H) + "x" + std::to_string(c.W));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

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
