#pragma once
// Plain CPU references (Eigen, fp32 unless noted) of every op: what the tests,
// `vggt-edge selfcheck` and the benchmarks compare the shaders against. Written
// for clarity, not speed: each is the PyTorch definition, nothing more.
#include <cstdint>
#include <span>
#include <vector>

namespace vge::ref {

// torch.nn.GELU() exact (erf) form, computed in double.
float gelu(float x);
float sigmoid(float x);

// Y[M,N] = X[M,K]·W[N,K]ᵀ + b (bias may be empty); accumulation in double.
void linear(std::span<const float> x, std::span<const float> w, std::span<const float> bias,
            int64_t M, int64_t N, int64_t K, std::span<float> y, bool gelu_after = false);

// nn.LayerNorm over the last dim C; weight/bias may be empty (no affine). Double accumulation.
void layer_norm(std::span<const float> x, std::span<const float> weight, std::span<const float> bias,
                int64_t rows, int64_t C, float eps, std::span<float> y);

// softmax(x * scale) per row, in double.
void softmax(std::span<const float> x, int64_t rows, int64_t C, float scale, std::span<float> y);

// Multi-head attention on the fused QKV layout: qkv [B, N, 3C] (C = H*d; q, k, v
// at column offsets 0, C, 2C; head h at h*d), o [B, N, C]:
// softmax(q·kᵀ·scale)·v per (b, h), materialised in double.
void attention_qkv(std::span<const float> qkv, int64_t B, int64_t N, int64_t H, int64_t d, float scale,
                   std::span<float> o);

}  // namespace vge::ref
