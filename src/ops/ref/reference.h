#pragma once
// Plain CPU references of every op: what the tests, `vggt-edge selfcheck` and the
// benchmarks compare the shaders against. Written for clarity, not speed: each is the
// PyTorch definition, nothing more. linear, layer_norm and softmax are Eigen expressions
// over Eigen::Map views of the inputs, computed in double and rounded to fp32 once at
// the end; the others are plain loops with the precision each comment states.
// One header for all; each op's definitions are in ref/<op>.cpp, named in the section lines below.
#include <cstdint>
#include <span>
#include <vector>

namespace vge::ref {

// --- elementwise (ref/elementwise.cpp) ---
// torch.nn.GELU() exact (erf) form, computed in double.
float gelu(float x);
float sigmoid(float x);

// --- gemm (ref/gemm.cpp) ---
// Y[M,N] = X[M,K]·W[N,K]ᵀ + b (bias may be empty); accumulation in double.
void linear(std::span<const float> x, std::span<const float> w, std::span<const float> bias,
            int64_t M, int64_t N, int64_t K, std::span<float> y, bool gelu_after = false);

// --- layer_norm (ref/layer_norm.cpp) ---
// nn.LayerNorm over the last dim C; weight/bias may be empty (no affine). Double accumulation.
void layer_norm(std::span<const float> x, std::span<const float> weight, std::span<const float> bias,
                int64_t rows, int64_t C, float eps, std::span<float> y);

// --- softmax (ref/softmax.cpp) ---
// softmax(x * scale) per row, in double.
void softmax(std::span<const float> x, int64_t rows, int64_t C, float scale, std::span<float> y);

// --- attention (ref/attention.cpp) ---
// Multi-head attention on the fused QKV layout: qkv [B, N, 3C] (C = H*d; q, k, v
// at column offsets 0, C, 2C; head h at h*d), o [B, N, C]:
// softmax(q·kᵀ·scale)·v per (b, h), materialised in double.
void attention_qkv(std::span<const float> qkv, int64_t B, int64_t N, int64_t H, int64_t d, float scale,
                   std::span<float> o);

// --- qk_norm_rope (ref/qk_norm_rope.cpp) ---
// Attention.q_norm/k_norm then RotaryPositionEmbedding2D on qkv [tokens, 3C], in place, as
// the PyTorch code reads: per half (y then x) of each head, cat(angles, angles) and
// rotate_features = cat(-x2, x1). Positions: token t % P < patch_start → 0, else row/col + 1.
// q_norm/k_norm: weight then bias [2d] or empty.
void qk_norm_rope(std::vector<float>& qkv, int64_t tokens, int64_t heads, int64_t d, std::span<const float> q_norm,
                  std::span<const float> k_norm, float eps, bool rope, float base, int64_t P, int64_t patch_start,
                  int64_t grid_w);

// --- patch_im2col (ref/patch_im2col.cpp) ---
// Conv2d(3, C, k, stride=k) of (img - mean)/std, flattened to [F*gh*gw, C] (PatchEmbed + flatten(2).T).
void patch_embed_conv(std::span<const float> images, int64_t F, int64_t H, int64_t W, int64_t k,
                      std::span<const float> weight, std::span<const float> bias, int64_t C, const float mean[3],
                      const float std_[3], std::span<float> out);

// The patch embed's normalise + unfold: col[f*gh*gw + p, c*ps*ps + ky*ps + kx] = (img - mean[c]) / std[c],
// images [F, 3, H, W] (the input of PatchEmbed.proj as a GEMM).
std::vector<float> patch_im2col(std::span<const float> images, int64_t F, int64_t H, int64_t W, int64_t ps,
                                const float mean[3], const float std_[3]);

// --- adaln_modulate (ref/adaln_modulate.cpp) ---
// gate * (LayerNorm(x) * (1 + scale) + shift) + x, mod = [shift | scale | gate].
void adaln_modulate(std::span<const float> x, std::span<const float> mod, int64_t rows, int64_t C, float eps,
                    std::span<float> y);

// --- conv2d (ref/conv2d.cpp) ---
// torch.nn.functional.conv2d on NCHW: x [F, C, H, W], w [OC, C, KH, KW], bias [OC] or empty.
std::vector<float> conv2d_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W,
                               std::span<const float> w, std::span<const float> bias, int64_t OC, int64_t KH,
                               int64_t KW, int64_t stride, int64_t pad);

// --- conv_transpose2d (ref/conv_transpose2d.cpp) ---
// torch.nn.functional.conv_transpose2d with kernel == stride == k, no padding: w [C, OC, k, k].
std::vector<float> conv_transpose2d_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W,
                                         std::span<const float> w, std::span<const float> bias, int64_t OC, int64_t k);

// --- resize_bilinear (ref/resize_bilinear.cpp) ---
// F.interpolate(mode="bilinear", align_corners=True) on NCHW.
std::vector<float> resize_bilinear_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t IH, int64_t IW,
                                        int64_t OH, int64_t OW);

// --- nhwc_layout (ref/nhwc_layout.cpp) ---
// Layout conversions for tests: NCHW ↔ NHWC.
std::vector<float> nchw_to_nhwc(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W);
std::vector<float> nhwc_to_nchw(std::span<const float> x, int64_t F, int64_t H, int64_t W, int64_t C);

// --- track head (vggt/heads/track_modules) ---
// --- avg_pool2x2_nhwc (ref/avg_pool2x2_nhwc.cpp) ---
// F.avg_pool2d(kernel_size=2, stride=2) on NCHW [F, C, H, W] → [F, C, H/2, W/2].
std::vector<float> avg_pool2x2_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W);

// --- sample_points_bilinear (ref/sample_points_bilinear.cpp) ---
// track_modules/utils.py bilinear_sampler (align_corners=True): input [B, C, H, W], pixel
// coordinates (x, y) [B, R, 2] → [B, C, R], through F.grid_sample's normalise/unnormalise and
// corner weights; border=false is padding_mode="zeros".
std::vector<float> bilinear_sampler_nchw(std::span<const float> input, int64_t B, int64_t C, int64_t H, int64_t W,
                                         std::span<const float> coords, int64_t R, bool border);

// --- corr_sample (ref/corr_sample.cpp) ---
// track_modules/blocks.py CorrBlock.corr_sample for one pyramid level, built as the official
// code does (full correlation volume, then bilinear_sampler with zero padding):
// fmaps [S, C, H, W], targets [S, N, C], coords [S, N, 2] at level 0 → [S, N, (2r+1)²],
// sampled at coords * level_scale + delta (delta = meshgrid(dy, dx, indexing="ij")).
std::vector<float> corr_sample_level(std::span<const float> fmaps, int64_t S, int64_t C, int64_t H, int64_t W,
                                     std::span<const float> targets, std::span<const float> coords, int64_t N,
                                     float level_scale, int64_t radius);

// --- kcenter (ops/ref/kcenter.cpp) ---
// What shaders/kcenter.comp keeps for a farthest-first traversal: min_j ||x_i - x_c_j||² over the
// centres (in double), -1 at the centres. x [n, d].
std::vector<float> kcenter_min_distances(std::span<const float> x, int64_t n, int64_t d,
                                         std::span<const int64_t> centres);

}  // namespace vge::ref
