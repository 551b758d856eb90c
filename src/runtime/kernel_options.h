#pragma once
// The kernel choices experiments and tests may override (README: VGGT_EDGE_GEMM_KERNEL, ...):
// read from the environment once, when a Context is made (ContextOptions::kernels), and held by
// the Context. The ops read ctx.kernel_options(), never the environment, so a test sets a choice
// on the context (tests/support/scoped_kernel_options.h) instead of mutating the process
// environment, and one process may hold contexts with different choices.
#include <cstdint>
#include <optional>

namespace vge {

// The GEMM kernels (ops/gemm.h explains each); here so that an override can name one.
enum class GemmKernel : uint8_t { Rotate, CoopMat, Tiled, KSplit };

// Register tile (rotate: a workgroup's TM rows × TN·lanes columns; tiled and ksplit: per thread /
// per workgroup; coopmat: accumulator matrices per subgroup).
struct GemmTile {
  uint32_t tm = 4, tn = 4;
};

// k-center's work split (ops/kcenter.h): rows per register block × the workgroup cap.
struct KCenterSplit {
  uint32_t rows = 0, max_groups = 0;
};

struct KernelOptions {
  // VGGT_EDGE_GEMM_KERNEL=rotate|coopmat|tiled|ksplit; none: the device's choice (ops::gemm_plan,
  // which refuses a kernel that cannot run the case).
  std::optional<GemmKernel> gemm_kernel;
  // VGGT_EDGE_GEMM_TILE=TMxTN; none: the kernel's default (the limits per kernel: ops::gemm_plan).
  std::optional<GemmTile> gemm_tile;
  // VGGT_EDGE_GEMM_PRECISION=fp16: the GEMM may round fp32 operands to fp16 (the coopmat kernel);
  // fp32 (the default) keeps operands as stored.
  bool gemm_fp16_operands = false;
  // VGGT_EDGE_ATTN_ROWS (1..64): queries per attention workgroup; 0: the device's default. Values
  // out of range are ignored, as they always were.
  uint32_t attention_rows = 0;
  // VGGT_EDGE_ATTN_KEYS (1..8): keys per lane per block; 0: the default (1).
  uint32_t attention_keys = 0;
  // VGGT_EDGE_KCENTER_SPLIT=ROWSxGROUPS; none: from the subgroup size (ops::kcenter_geometry).
  std::optional<KCenterSplit> kcenter_split;

  // The variables above; throws Error naming the variable when one is malformed (what can be
  // checked without a device: the name of a kernel, the form TMxTN, fp32|fp16).
  static KernelOptions from_environment();
};

// The parsers from_environment uses, one per variable, for tests that pick a case's kernel by
// name. nullptr or "" is "not set" (nullopt); a malformed value throws Error as above.
std::optional<GemmKernel> parse_gemm_kernel(const char* text);
std::optional<GemmTile> parse_gemm_tile(const char* text);
bool parse_gemm_fp16_operands(const char* text);
std::optional<KCenterSplit> parse_kcenter_split(const char* text);

}  // namespace vge
