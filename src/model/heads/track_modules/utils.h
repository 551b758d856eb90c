#pragma once
// vggt/heads/track_modules/utils.py: the tracker's sin/cos embeddings. They are computed on
// the host: a few hundred values per iteration (tracks × frames × 20) whose arguments must be
// rounded to fp32 exactly as the reference does (the flow frequencies reach 750 rad/px, so
// the product's rounding matters more than the sin itself).
#include <cstdint>
#include <vector>

namespace vge::model::track {

// get_2d_embedding(xy, C, cat_coords=False) for points [P, 2]: [P, 2C] =
// [sin(x·f0), cos(x·f0), sin(x·f1), ...] then the same for y, with the linear frequencies
// f_k = 2k · 1000 / C (k < C/2), products in fp32.
std::vector<float> get_2d_embedding(const std::vector<float>& xy, int64_t C);

// get_2d_sincos_pos_embed(C, (H, W)) sampled at pixel points [P, 2] with bilinear_sampler's
// border padding and align_corners=True (sample_features4d): [P, C]. Channels [0, C/2) encode x,
// [C/2, C) encode y, each as [sin(pos·ω_k), cos(pos·ω_k)], ω_k = 10000^(-k/(C/4)).
std::vector<float> sampled_sincos_pos_embed(const std::vector<float>& xy, int64_t C, int64_t H, int64_t W);

}  // namespace vge::model::track
