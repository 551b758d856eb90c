#include "runtime/kernel_options.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "runtime/vk_check.h"

namespace vge {

namespace {
bool unset(const char* text) { return !text || !*text; }

// The default when the value is not a number in [1, max] (atoi's reading, as before).
uint32_t in_range_or_zero(const char* text, uint32_t max) {
  const int v = text ? std::atoi(text) : 0;
  return v >= 1 && uint32_t(v) <= max ? uint32_t(v) : 0;
}
}  // namespace

std::optional<GemmKernel> parse_gemm_kernel(const char* text) {
  if (unset(text)) return std::nullopt;
  const std::string v = text;
  if (v == "rotate") return GemmKernel::Rotate;
  if (v == "coopmat") return GemmKernel::CoopMat;
  if (v == "tiled") return GemmKernel::Tiled;
  if (v == "ksplit") return GemmKernel::KSplit;
  throw Error("VGGT_EDGE_GEMM_KERNEL=" + v + ": expected rotate, coopmat, tiled or ksplit");
}

std::optional<GemmTile> parse_gemm_tile(const char* text) {
  if (unset(text)) return std::nullopt;
  unsigned a = 0, b = 0;
  // TM*TN is bounded per kernel by ops::gemm_plan (16 for coopmat, 256 otherwise).
  if (std::sscanf(text, "%ux%u", &a, &b) != 2 || a < 1 || b < 1)
    throw Error(std::string("VGGT_EDGE_GEMM_TILE=") + text + ": expected TMxTN, e.g. 8x4 (2x2 for the coopmat kernel)");
  return GemmTile{a, b};
}

bool parse_gemm_fp16_operands(const char* text) {
  if (unset(text) || std::string(text) == "fp32") return false;
  if (std::string(text) == "fp16") return true;
  throw Error(std::string("VGGT_EDGE_GEMM_PRECISION=") + text + ": expected fp32 (operands as stored) or fp16");
}

std::optional<KCenterSplit> parse_kcenter_split(const char* text) {
  if (!text) return std::nullopt;  // set but empty is malformed, as before
  unsigned r = 0, m = 0;
  // ROWS <= the subgroup size is checked by ops::kcenter_geometry.
  if (std::sscanf(text, "%ux%u", &r, &m) != 2 || r < 1 || m < 1)
    throw Error(std::string("VGGT_EDGE_KCENTER_SPLIT=") + text + ": expected ROWSxGROUPS, e.g. 8x64");
  return KCenterSplit{r, m};
}

KernelOptions KernelOptions::from_environment() {
  KernelOptions o;
  o.gemm_kernel = parse_gemm_kernel(std::getenv("VGGT_EDGE_GEMM_KERNEL"));
  o.gemm_tile = parse_gemm_tile(std::getenv("VGGT_EDGE_GEMM_TILE"));
  o.gemm_fp16_operands = parse_gemm_fp16_operands(std::getenv("VGGT_EDGE_GEMM_PRECISION"));
  o.attention_rows = in_range_or_zero(std::getenv("VGGT_EDGE_ATTN_ROWS"), 64);
  o.attention_keys = in_range_or_zero(std::getenv("VGGT_EDGE_ATTN_KEYS"), 8);
  o.kcenter_split = parse_kcenter_split(std::getenv("VGGT_EDGE_KCENTER_SPLIT"));
  return o;
}

}  // namespace vge
