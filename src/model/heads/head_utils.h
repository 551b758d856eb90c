#pragma once
// vggt/heads/utils.py on the host: the uv position grid and its sin/cos embedding
// that the DPT heads add (×0.1) to their feature maps.
#include <cstdint>
#include <vector>

namespace vge::model {

// create_uv_grid(width, height, aspect_ratio) → [height, width, 2] (u, v), fp32 linspace.
std::vector<float> create_uv_grid(int64_t width, int64_t height, double aspect_ratio);

// position_grid_to_embed(uv [H, W, 2], dim) * ratio → NHWC [H, W, dim]:
// cat(sincos(u, dim/2), sincos(v, dim/2)), sincos = cat(sin(pos·ω), cos(pos·ω)),
// ω_d = 1 / omega_0^(d / (dim/4)).
std::vector<float> uv_pos_embed(int64_t width, int64_t height, double aspect_ratio, int64_t dim, float ratio = 0.1f,
                                double omega_0 = 100.0);

}  // namespace vge::model
