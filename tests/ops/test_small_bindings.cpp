// Ops whose operands are larger than any one binding of the device (a profile of 16 KiB storage
// bindings, 64-texel views and 256-byte offsets, tests/data/device_profiles/testing/small_bindings.json):
// the shapes here are small, but relative to the limits they are what 8 frames of 518² are to
// MoltenVK and the spec minimum (65,536 texels, 128 MiB; the fused QKV is 129 MiB, a DPT head's
// full-resolution map 137 MB per frame). Each op's split runs against its CPU reference:
// attention by chunks of batches and by groups of heads, conv2d by bands of rows, the GEMM on rows
// narrower than the offset alignment.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "ops/attention.h"
#include "ops/conv2d.h"
#include "ops/gemm.h"
#include "ops/ref/reference.h"
#include "ops/row_chunks.h"
#include "support/gpu_fixture.h"
#include "support/scoped_env.h"
#include "support/test_data.h"

namespace vge::test {
namespace {

const std::string kProfile = (vge::test::data_dir() / "device_profiles/testing/small_bindings.json").string();

class SmallBindings : public ::testing::Test {
 protected:
  void SetUp() override {
    const ScopedEnv env("VGGT_EDGE_LIMITS", kProfile.c_str());
    ctx_ = std::make_unique<Context>();
    ASSERT_EQ(ctx_->caps().max_storage_buffer_range, 16384u);
    ASSERT_EQ(ctx_->caps().max_texel_buffer_elements, 64u);
    ASSERT_EQ(ctx_->caps().min_storage_buffer_offset_alignment, 256u);
  }
  void TearDown() override {
    if (!ctx_) return;  // SetUp failed (and said why)
    EXPECT_EQ(ctx_->validation_messages(), 0) << "validation messages under the profile";
  }
  // Floats one binding holds: the QKV cases below must exceed it for the test to mean anything.
  int64_t binding_floats() const {
    return std::max(ops::binding_limit_elements(*ctx_, DType::F32, VK_FORMAT_UNDEFINED),
                    ops::binding_limit_elements(*ctx_, DType::F32, VK_FORMAT_R32G32B32A32_SFLOAT));
  }
  void attention_matches(int64_t B, int64_t N, int64_t H, int64_t d, uint32_t seed) {
    const int64_t C = H * d;
    ASSERT_GT(B * N * 3 * C, binding_floats()) << "the fused QKV must not fit one binding";
    auto qkv = random_floats(B * N * 3 * C, seed, -2.f, 2.f);
    GuardedTensor tq(*ctx_, {B, N, 3 * C}, &qkv), to(*ctx_, {B, N, C});
    Recorder rec(*ctx_);
    ops::attention_qkv(rec, tq, H, to);
    rec.run();
    std::vector<float> want(size_t(B * N * C));
    ref::attention_qkv(qkv, B, N, H, d, 1.0f / std::sqrt(float(d)), want);
    const std::string what = "B" + std::to_string(B) + " N" + std::to_string(N) + " H" + std::to_string(H) + " d" +
                             std::to_string(d);
    expect_close(to.to_host(), want, 2e-6, 1e-11, what);
    EXPECT_EQ(to.corrupted_guards() + tq.corrupted_guards(), 0u) << what;
  }
  std::unique_ptr<Context> ctx_;
};

TEST_F(SmallBindings, AttentionSplitsByBatchesWhereABatchFits) {
  attention_matches(12, 9, 2, 8, test_seed());  // frame attention: 432 floats a batch, chunks of 8 and 4
  attention_matches(30, 5, 3, 4, test_seed() + 1);
}

TEST_F(SmallBindings, AttentionSplitsByHeadGroupsWhereOneBatchIsTooLarge) {
  attention_matches(1, 101, 4, 16, test_seed());     // global attention: two groups of 2 heads
  attention_matches(2, 61, 3, 16, test_seed() + 1);  // two batches, one group of 3 heads each
  attention_matches(1, 200, 3, 6, test_seed() + 2);  // head_dim 6: the zero-padded copy, then groups of 2
}

TEST_F(SmallBindings, AttentionRefusesAHeadLargerThanABindingByName) {
  const int64_t N = 600, H = 2, d = 8;  // one head of one batch: 4800 floats
  GuardedTensor tq(*ctx_, {1, N, 3 * H * d}), to(*ctx_, {1, N, H * d});
  Recorder rec(*ctx_);
  try {
    ops::attention_qkv(rec, tq, H, to);
    FAIL() << "expected a refusal";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("attention: one head of 600 tokens"), std::string::npos) << e.what();
  }
}

TEST_F(SmallBindings, Conv2dSplitsAFrameLargerThanABindingIntoBandsOfRows) {
  struct Case {
    int64_t F, C, H, W, OC, k, stride, pad;
  };
  const Case cases[] = {
      {2, 8, 41, 13, 4, 3, 1, 1},  // vec4 segments; the bands' outputs are not on 256 bytes: computed aside
      {1, 8, 61, 9, 4, 3, 2, 1},   // stride 2: a band reads the rows between its outputs' windows
      {1, 5, 70, 13, 4, 3, 1, 1},  // C not a multiple of 4: float segments
      {2, 4, 90, 12, 8, 3, 2, 0},  // no padding
  };
  uint32_t seed = test_seed();
  for (const Case& c : cases) {
    const int64_t OH = (c.H + 2 * c.pad - c.k) / c.stride + 1, OW = (c.W + 2 * c.pad - c.k) / c.stride + 1;
    ASSERT_GT(c.H * c.W * c.C, binding_floats()) << "one frame must not fit one binding";
    auto x = random_floats(c.F * c.C * c.H * c.W, seed++), w = random_floats(c.OC * c.C * c.k * c.k, seed++),
         b = random_floats(c.OC, seed++);
    const auto xh = ref::nchw_to_nhwc(x, c.F, c.C, c.H, c.W);
    const auto wg = ops::conv_weight_to_gemm(w, c.OC, c.C, c.k, c.k);
    GuardedTensor tx(*ctx_, {c.F, c.H, c.W, c.C}, &xh), tw(*ctx_, {c.OC, c.k * c.k * c.C}, &wg), tb(*ctx_, {c.OC}, &b),
        ty(*ctx_, {c.F, OH, OW, c.OC});
    Recorder rec(*ctx_);
    const TensorView bv = tb.view();
    ops::conv2d(rec, tx, tw, &bv, {c.k, c.k, c.stride, c.pad}, ty, ops::Activation::None);
    rec.run();
    const auto want = ref::conv2d_nchw(x, c.F, c.C, c.H, c.W, w, b, c.OC, c.k, c.k, c.stride, c.pad);
    const std::string what = "conv " + std::to_string(c.H) + "x" + std::to_string(c.W) + "x" + std::to_string(c.C) +
                             " stride " + std::to_string(c.stride) + " pad " + std::to_string(c.pad);
    expect_close(ref::nhwc_to_nchw(ty.to_host(), c.F, OH, OW, c.OC), want, 2e-6 * double(c.C * c.k * c.k), 1e-11, what);
    EXPECT_EQ(ty.corrupted_guards(), 0u) << what;
  }
}

// Rows of 1-3 floats: a chunk of 16 rows (the GEMM's old granule) ends 64-192 bytes in, not on the
// 256 bytes the next chunk's binding must start at (a DPT head's last 1×1 conv, N = 2, on MoltenVK).
TEST_F(SmallBindings, LinearOnRowsNarrowerThanTheOffsetAlignment) {
  uint32_t seed = test_seed();
  for (const int64_t N : {1, 2, 3}) {
    const int64_t M = 1001, K = 13;  // x chunks of 310 rows: 304 at a granule of 16
    auto x = random_floats(M * K, seed++), w = random_floats(N * K, seed++), b = random_floats(N, seed++);
    GuardedTensor tx(*ctx_, {M, K}, &x), tw(*ctx_, {N, K}, &w), tb(*ctx_, {N}, &b), ty(*ctx_, {M, N});
    Recorder rec(*ctx_);
    const TensorView bv = tb.view();
    ops::linear(rec, tx, ops::GemmWeight(tw.view()), &bv, ty);
    rec.run();
    std::vector<float> want(size_t(M * N));
    ref::linear(x, w, b, M, N, K, want);
    expect_close(ty.to_host(), want, 2e-6 * double(K), 1e-11, "linear N=" + std::to_string(N));
    EXPECT_EQ(ty.corrupted_guards(), 0u);
  }
}

}  // namespace
}  // namespace vge::test
