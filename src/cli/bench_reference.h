#pragma once
// The CPU references of `bench attention|conv|kcenter`: what a user would run on this CPU, not a
// strawman. Matrix products go through OpenBLAS (kernels chosen at run time for this CPU, all its
// threads); the loops around them (gathers, softmax, im2col, distances) run on every core with
// OpenMP and are compiled for the host's instruction set by function multiversioning
// (target_clones: AVX-512, AVX2 or baseline, chosen when the program loads), so the portable
// product binary still measures against a native reference.
//
// OpenBLAS is opened at run time (dlopen libopenblas.so.0, or VGGT_EDGE_OPENBLAS=FILE), not
// linked: only the benches use it, and an edge device or the relocatable bundle should not carry
// 37 MB of CPU kernels for them. Without it the products fall back to Eigen, which still checks
// the kernels' answers, but nothing is timed against it (Eigen here is built for baseline x86-64:
// a ratio against it would flatter us); the benches say so.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vge::cli {

struct CpuReferenceInfo {
  std::string isa;      // widest vector ISA the loops run with: "avx512f", "avx2" or "baseline x86-64"
  int threads = 1;      // OpenMP threads of the loops (OpenBLAS uses as many)
  std::string blas;     // "OpenBLAS <core>, N threads"; empty when there is no OpenBLAS
  std::string missing;  // why there is none (the library names tried)
  bool timed() const { return !blas.empty(); }  // a speed reference exists
  std::string blas_or_why() const { return timed() ? blas : "none: " + missing; }
  // A reference figure for --json: the value, or null when nothing was timed.
  nlohmann::json figure(double v) const { return timed() ? nlohmann::json(v) : nlohmann::json(); }
  std::string text() const;  // one line for the benches' output
};
CpuReferenceInfo cpu_reference_info();

// C = alpha · A·B (B [k, n]) or A·Bᵀ (B [n, k]), row-major and dense: OpenBLAS's sgemm, else Eigen.
void reference_sgemm(bool transpose_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a, const float* b,
                     float* c);

// softmax(Q·Kᵀ/√d)·V per (batch, head) of a fused [B, N, 3·heads·dim] QKV, scores materialised per
// head as PyTorch's explicit path does; out [B, N, heads·dim].
void reference_attention(const float* qkv, int64_t B, int64_t N, int64_t heads, int64_t dim, float* out);

// NHWC conv: im2col into [F·OH·OW, k·k·C] (column order ky, kx, c), then col · Wᵀ + b with
// W [OC, k·k·C]. out [F, OH, OW, OC].
void reference_conv_nhwc(const float* x, int64_t F, int64_t H, int64_t W, int64_t C, const float* w, const float* b,
                         int64_t OC, int64_t k, int64_t stride, int64_t pad, float* out);

// Farthest-first traversal from `first` over [n, dim] rows in fp32 (the product's reference in
// double is select::farthest_first_cpu): the centres in order and the covering radius.
struct FarthestFirstResult {
  std::vector<int64_t> order;
  double radius = 0;
};
FarthestFirstResult reference_farthest_first(const float* x, int64_t n, int64_t dim, int64_t first, int64_t k);

}  // namespace vge::cli
