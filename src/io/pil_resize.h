#pragma once
// PIL's Image.resize(..., Image.BICUBIC) for 8-bit RGB, reproduced exactly
// (Pillow's Resample.c): Keys cubic a = -0.5, support widened by the scale when
// downsampling (antialias), weights normalised then rounded to 22-bit fixed point,
// horizontal pass first, each pass rounded and clipped to uint8. VGGT's
// load_and_preprocess_images resizes with PIL, so this keeps our inputs identical
// to the official pipeline's; OpenCV's INTER_CUBIC (a = -0.75, no antialias) differs
// (see tools/measure_resize.py and the README).
#include <cstdint>
#include <vector>

namespace vge::io {

// rgb: interleaved H×W×3 uint8 → oh×ow×3.
std::vector<uint8_t> pil_resize_bicubic(const std::vector<uint8_t>& rgb, int width, int height, int out_width,
                                        int out_height);

}  // namespace vge::io
