// The kernel-choice variables (README) as the Context reads them once: each parsed as the ops
// used to parse it on every call, malformed values refused with the variable's name, ATTN_*
// values out of range ignored. The environment is really what is tested here (ScopedEnv).
#include <gtest/gtest.h>

#include <string>

#include "runtime/context.h"
#include "runtime/kernel_options.h"
#include "runtime/vk_check.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

// Every variable unset for the scope, so that a developer's shell does not change the result.
struct CleanKernelEnvironment {
  ScopedEnv kernel{"VGGT_EDGE_GEMM_KERNEL", nullptr}, tile{"VGGT_EDGE_GEMM_TILE", nullptr},
      precision{"VGGT_EDGE_GEMM_PRECISION", nullptr}, rows{"VGGT_EDGE_ATTN_ROWS", nullptr},
      keys{"VGGT_EDGE_ATTN_KEYS", nullptr}, split{"VGGT_EDGE_KCENTER_SPLIT", nullptr};
};

void expect_refused(const char* name, const char* value, const std::string& message) {
  const ScopedEnv env(name, value);
  try {
    KernelOptions::from_environment();
    ADD_FAILURE() << name << "=" << value << " should be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(KernelOptions, UnsetMeansTheDevicesChoice) {
  const CleanKernelEnvironment clean;
  const KernelOptions o = KernelOptions::from_environment();
  EXPECT_FALSE(o.gemm_kernel);
  EXPECT_FALSE(o.gemm_tile);
  EXPECT_FALSE(o.gemm_fp16_operands);
  EXPECT_EQ(o.attention_rows, 0u);
  EXPECT_EQ(o.attention_keys, 0u);
  EXPECT_FALSE(o.kcenter_split);
}

TEST(KernelOptions, EveryVariableIsRead) {
  const CleanKernelEnvironment clean;
  const ScopedEnv kernel("VGGT_EDGE_GEMM_KERNEL", "tiled"), tile("VGGT_EDGE_GEMM_TILE", "8x4"),
      precision("VGGT_EDGE_GEMM_PRECISION", "fp16"), rows("VGGT_EDGE_ATTN_ROWS", "3"), keys("VGGT_EDGE_ATTN_KEYS", "8"),
      split("VGGT_EDGE_KCENTER_SPLIT", "4x16");
  const KernelOptions o = ContextOptions{}.kernels;  // what a Context made now would hold
  EXPECT_EQ(o.gemm_kernel, GemmKernel::Tiled);
  ASSERT_TRUE(o.gemm_tile);
  EXPECT_EQ(o.gemm_tile->tm, 8u);
  EXPECT_EQ(o.gemm_tile->tn, 4u);
  EXPECT_TRUE(o.gemm_fp16_operands);
  EXPECT_EQ(o.attention_rows, 3u);
  EXPECT_EQ(o.attention_keys, 8u);
  ASSERT_TRUE(o.kcenter_split);
  EXPECT_EQ(o.kcenter_split->rows, 4u);
  EXPECT_EQ(o.kcenter_split->max_groups, 16u);
  EXPECT_EQ(parse_gemm_kernel("rotate"), GemmKernel::Rotate);
  EXPECT_EQ(parse_gemm_kernel("coopmat"), GemmKernel::CoopMat);
  EXPECT_EQ(parse_gemm_kernel("ksplit"), GemmKernel::KSplit);
  EXPECT_FALSE(parse_gemm_fp16_operands("fp32"));
}

TEST(KernelOptions, MalformedValuesNameTheVariable) {
  const CleanKernelEnvironment clean;
  expect_refused("VGGT_EDGE_GEMM_KERNEL", "fast", "VGGT_EDGE_GEMM_KERNEL=fast: expected rotate, coopmat, tiled or ksplit");
  expect_refused("VGGT_EDGE_GEMM_TILE", "8", "VGGT_EDGE_GEMM_TILE=8: expected TMxTN");
  expect_refused("VGGT_EDGE_GEMM_TILE", "0x4", "VGGT_EDGE_GEMM_TILE=0x4: expected TMxTN");
  expect_refused("VGGT_EDGE_GEMM_PRECISION", "bf16", "VGGT_EDGE_GEMM_PRECISION=bf16: expected fp32");
  expect_refused("VGGT_EDGE_KCENTER_SPLIT", "8", "VGGT_EDGE_KCENTER_SPLIT=8: expected ROWSxGROUPS");
}

TEST(KernelOptions, AttentionValuesOutOfRangeAreIgnored) {
  const CleanKernelEnvironment clean;
  const ScopedEnv rows("VGGT_EDGE_ATTN_ROWS", "65"), keys("VGGT_EDGE_ATTN_KEYS", "zero");
  const KernelOptions o = KernelOptions::from_environment();
  EXPECT_EQ(o.attention_rows, 0u);
  EXPECT_EQ(o.attention_keys, 0u);
}

}  // namespace
}  // namespace vge::test
