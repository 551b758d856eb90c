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

}  // namespace vge::ref
