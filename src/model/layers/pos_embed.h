#pragma once
// DINOv2's interpolate_pos_encoding on the host: the patch-grid part of pos_embed
// resized to the input's grid with torch's antialiased bicubic (F.interpolate(...,
// mode="bicubic", antialias=True): Keys kernel a = -0.5 as PIL, support widened by
// the scale when downsampling, weights renormalised), in fp32. Runs once per grid.
#include <cstdint>
#include <vector>

namespace vge::model {

// src [C, ih, iw] → [C, oh, ow]; separable: width first, then height, an unchanged
// dimension is skipped, as ATen's separable AA kernel does.
std::vector<float> resize_bicubic_antialias(const std::vector<float>& src, int64_t C, int64_t ih, int64_t iw,
                                            int64_t oh, int64_t ow);

// pos_embed [1, 1 + M*M, C] → [1 + gh*gw, C] (cls row first). Returns pos_embed unchanged
// when the grid already matches and is square (the official early return).
std::vector<float> interpolate_pos_encoding(const std::vector<float>& pos_embed, int64_t C, int64_t gh, int64_t gw,
                                            bool antialias = true);

}  // namespace vge::model
