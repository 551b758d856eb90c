// Storage-buffer reads (shaders/common/operand_reads.glsl, ops/operand_reads.h): on a device whose
// texel buffers are too small for an operand (here a profile of 16 texels and no fp16 texel views,
// tests/data/device_profiles/testing/storage_reads.json), every op that reads through texel
// buffers picks its "_sr" variant and still matches the CPU reference at odd shapes. (The op
// tests also run under that profile: tools/device_profiles.sh, a step of .ci/run.) Here: that the
// variant is the one chosen, op by op, with a result check each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "gemm_test_support.h"
#include "ops/attention.h"
#include "ops/conv2d.h"
#include "ops/elementwise.h"
#include "ops/gemm.h"
#include "ops/kcenter.h"
#include "ops/layer_norm.h"
#include "ops/ref/reference.h"
#include "ops/resize_bilinear.h"
#include "support/test_data.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

const std::string kProfile = (vge::test::data_dir() / "device_profiles/testing/storage_reads.json").string();

// A context under the profile, recording the shaders it builds.
class StorageReads : public ::testing::Test {
 protected:
  void SetUp() override {
    const ScopedEnv env("VGGT_EDGE_LIMITS", kProfile.c_str());
    ctx_ = std::make_unique<Context>();
    ASSERT_EQ(ctx_->caps().max_texel_buffer_elements, 16u);
    ASSERT_FALSE(ctx_->caps().texel_f16);
    ctx_->set_kernel_observer([this](const KernelSpec& s) { built_.insert(s.shader); });
  }
  void TearDown() override {
    if (!ctx_) return;  // SetUp failed (and said why)
    EXPECT_EQ(ctx_->validation_messages(), 0) << "validation messages under the profile";
  }
  bool built(const std::string& shader) const { return built_.count(shader) > 0; }
  std::unique_ptr<Context> ctx_;
  std::set<std::string> built_;
};

TEST_F(StorageReads, LinearEveryFormatAndKernel) {
  Context& ctx = *ctx_;
  struct Case {
    ops::WeightFormat fmt;
    const char* kernel;
    DType x;
    const char* shader;
  };
  const Case cases[] = {
      // (the rotate kernel reads weights packed for its lane count: ops/gemm_weight.h)
      {ops::WeightFormat::F32, "rotate", DType::F32, "gemm_rotate_f32_packed_sr"},
      {ops::WeightFormat::I8, "rotate", DType::F16, "gemm_rotate_int8_packed_sr_xf16"},
      {ops::WeightFormat::I4, "rotate", DType::F32, "gemm_rotate_int4_packed_sr"},
      {ops::WeightFormat::F16, "tiled", DType::F16, "gemm_tiled_f16_sr_xf16"},
      {ops::WeightFormat::I8, "tiled", DType::F32, "gemm_tiled_int8_sr"},
      {ops::WeightFormat::I4, "tiled", DType::F16, "gemm_tiled_int4_sr_xf16"},
  };
  const int64_t M = 37, N = 29, K = 64;  // odd M and N; K a whole int4 group multiple
  const uint32_t seed = test_seed();
  for (const Case& c : cases) {
    const ScopedKernelOptions kernel(ctx, [&](KernelOptions& o) { o.gemm_kernel = parse_gemm_kernel(c.kernel); });
    auto xh = random_floats(M * K, seed), wh = random_floats(N * K, seed + 1), bh = random_floats(N, seed + 2);
    if (c.x == DType::F16)
      for (float& v : xh) v = f16_to_f32(f32_to_f16(v));  // what the device holds
    const TestWeight w = upload_test_weight(ctx, c.fmt, wh, N, K);
    GuardedTensor x(ctx, {M, K}, &xh, c.x), b(ctx, {N}, &bh), y(ctx, {M, N});
    Recorder rec(ctx);
    const TensorView bv = b.view();
    ops::linear(rec, x, w.device.weight, &bv, y);
    rec.run();
    std::vector<float> want(size_t(M * N));
    ref::linear(xh, w.values, bh, M, N, K, want);
    expect_linear_result(c.shader, y, want, 2e-6 * double(K) + 2e-6, 0.0, 1e-11, {&x, &b});  // test_gemm_weights' bound
    EXPECT_TRUE(built(c.shader)) << c.shader << " was not built";
  }
}

TEST_F(StorageReads, AttentionConvResizeKCenter) {
  Context& ctx = *ctx_;
  const uint32_t seed = test_seed();
  {  // attention: 2 batches of 13 tokens, 3 heads of 8
    const int64_t B = 2, N = 13, H = 3, d = 8, C = H * d;
    auto qkv = random_floats(B * N * 3 * C, seed);
    GuardedTensor tq(ctx, {B, N, 3 * C}, &qkv), to(ctx, {B, N, C});
    Recorder rec(ctx);
    ops::attention_qkv(rec, tq, H, to);
    rec.run();
    std::vector<float> want(size_t(B * N * C));
    ref::attention_qkv(qkv, B, N, H, d, 1.0f / std::sqrt(float(d)), want);
    expect_close(to.to_host(), want, 2e-6, 1e-11, "attention_sr");
    EXPECT_TRUE(built("attention_sr"));
  }
  // conv2d (its im2col) and the bilinear resize on NHWC against the CPU reference.
  auto conv_matches = [&](int64_t F, int64_t Cin, int64_t Hh, int64_t W, int64_t OC, int64_t k, int64_t stride,
                          int64_t pad, uint32_t s, const std::string& what) {
    const int64_t OH = (Hh + 2 * pad - k) / stride + 1, OW = (W + 2 * pad - k) / stride + 1;
    auto x = random_floats(F * Cin * Hh * W, s), w = random_floats(OC * Cin * k * k, s + 1), b = random_floats(OC, s + 2);
    auto xh = ref::nchw_to_nhwc(x, F, Cin, Hh, W);
    auto wg = ops::conv_weight_to_gemm(w, OC, Cin, k, k);
    GuardedTensor tx(ctx, {F, Hh, W, Cin}, &xh), tw(ctx, {OC, k * k * Cin}, &wg), tb(ctx, {OC}, &b),
        ty(ctx, {F, OH, OW, OC});
    Recorder rec(ctx);
    const TensorView bv = tb.view();
    ops::conv2d(rec, tx, tw, &bv, {k, k, stride, pad}, ty, ops::Activation::None);
    rec.run();
    const auto want = ref::conv2d_nchw(x, F, Cin, Hh, W, w, b, OC, k, k, stride, pad);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), F, OH, OW, OC), want, 2e-6 * Cin * k * k, 1e-11, what);
  };
  auto resize_matches = [&](int64_t F, int64_t C, int64_t IH, int64_t IW, int64_t OH, int64_t OW, uint32_t s,
                            const std::string& what) {
    auto x = random_floats(F * C * IH * IW, s);
    auto xh = ref::nchw_to_nhwc(x, F, C, IH, IW);
    GuardedTensor tx(ctx, {F, IH, IW, C}, &xh), ty(ctx, {F, OH, OW, C});
    Recorder rec(ctx);
    ops::resize_bilinear(rec, tx, ty);
    rec.run();
    const auto want = ref::resize_bilinear_nchw(x, F, C, IH, IW, OH, OW);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), F, OH, OW, C), want, 5e-6, 1e-12, what);
  };
  for (const int64_t Cin : {5, 8}) {  // 3x3 stride 2; Cin = 8: vec4 segments
    conv_matches(2, Cin, 9, 7, 6, 3, 2, 1, seed + 1, "conv2d_sr");
    EXPECT_TRUE(built(Cin % 4 == 0 ? "conv2d_v4_sr" : "conv2d_sr"));
  }
  for (const int64_t Cc : {3, 8}) {  // 9x7 -> 13x5; 8 channels: vec4s
    resize_matches(2, Cc, 9, 7, 13, 5, seed + 4, "resize_bilinear_sr");
    EXPECT_TRUE(built(Cc % 4 == 0 ? "resize_bilinear_v4_sr" : "resize_bilinear_sr"));
  }
  // Inputs of exactly the 16 texels a view holds: the aligned binding may need one more, so storage
  // reads (the tiny model's 2x2x16 DPT resize and its im2col once threw "exceeds one binding" here).
  resize_matches(1, 16, 2, 2, 3, 3, seed + 8, "resize of 16 texels");
  conv_matches(1, 16, 2, 2, 4, 3, 1, 1, seed + 9, "conv of 16 texels");
  {  // LayerNorm and add on whole vec4s: their storage-read vec4 variants
    const int64_t rows = 7, C = 36;
    auto x = random_floats(rows * C, seed + 5), w = random_floats(C, seed + 6), b = random_floats(C, seed + 7);
    GuardedTensor tx(ctx, {rows, C}, &x), tw(ctx, {C}, &w), tb(ctx, {C}, &b), ty(ctx, {rows, C}), ts(ctx, {rows, C});
    Recorder rec(ctx);
    const TensorView wv = tw.view(), bv = tb.view();
    ops::layer_norm(rec, tx, &wv, &bv, 1e-6f, ty);
    ops::add(rec, tx, tb.view(), ts);  // b broadcast over the rows
    rec.run();
    std::vector<float> want(rows * C), want_sum(rows * C);
    ref::layer_norm(x, w, b, rows, C, 1e-6f, want);
    for (int64_t i = 0; i < rows * C; ++i) want_sum[i] = x[i] + b[i % C];
    expect_close(ty.to_host(), want, 2e-5, 1e-11, "layer_norm_v4_sr");
    expect_close(ts.to_host(), want_sum, 0, 0, "elementwise_v4_sr");
    EXPECT_TRUE(built("layer_norm_v4_sr"));
    EXPECT_TRUE(built("elementwise_v4_sr"));
  }
  for (const int64_t D : {12, 7}) {  // kcenter: vec4 rows and scalar rows
    const int64_t n = 41, kk = 5;
    auto x = random_floats(n * D, seed + 5 + uint32_t(D));
    GuardedTensor tx(ctx, {n, D}, &x);
    ops::KCenterBuffers out(ctx, n, kk);
    Recorder rec(ctx);
    ops::record_farthest_first(rec, tx, 0, kk, out.views());
    rec.run();
    const auto r = ops::read_farthest_first(ctx, out.views(), kk);
    const std::vector<int64_t>& centres = r.order;
    EXPECT_EQ(centres.front(), 0);
    expect_close(r.min_dist, ref::kcenter_min_distances(x, n, D, centres), 1e-6 * double(D) * 16.0, 1e-10, "kcenter_sr");
    EXPECT_TRUE(built(D % 4 == 0 ? "kcenter_f32_vec4_sr" : "kcenter_f32_sr"));
  }
}

// The storage path reaches as far as maxStorageBufferRange, not further (the selection falls back
// to its CPU traversal beyond it).
TEST_F(StorageReads, KCenterFitsUpToTheStorageRange) {
  Context& ctx = *ctx_;
  const int64_t rows = int64_t(ctx.caps().max_storage_buffer_range / 16);  // rows of 4 floats
  EXPECT_TRUE(ops::kcenter_fits(ctx, rows, 4));
  EXPECT_FALSE(ops::kcenter_fits(ctx, rows + 1, 4));
}

}  // namespace
}  // namespace vge::test
