#pragma once
// vggt/utils/load_fn.py load_and_preprocess_images, in C++: decode (OpenCV), RGBA
// composited on white, RGB, resize with PIL's bicubic (io/pil_resize.h), then
//   crop: width 518, height round(h * 518 / w / 14) * 14, centre-crop heights over 518;
//   pad:  longest side 518, the other rounded to a multiple of 14, white padding to 518².
// Mixed sizes are padded (white) to the largest, as the official function does.
// Floats in [0, 1], [S, 3, H, W]. Each image's transform is kept so cameras can be
// mapped back to the original pixels.
#include <filesystem>
#include <string>
#include <vector>

namespace vge::io {

enum class PreprocessMode { Crop, Pad };
PreprocessMode parse_preprocess_mode(const std::string& s);  // "crop" | "pad"

struct PixelXY {
  double x = 0, y = 0;
};

// Original pixel (x, y) ↦ model pixel (x * scale_x + offset_x, y * scale_y + offset_y): the
// resize, then the crop (negative offset) or padding (positive offset). No half-pixel shift:
// the convention every vggt-edge reader and writer shares. to_original is its inverse, the
// one place model pixels (principal points, tracks) are mapped back to the original image.
struct ImageTransform {
  int original_width = 0, original_height = 0;
  int resized_width = 0, resized_height = 0;
  double scale_x = 1, scale_y = 1, offset_x = 0, offset_y = 0;

  PixelXY to_model(double x, double y) const { return {x * scale_x + offset_x, y * scale_y + offset_y}; }
  PixelXY to_original(double x, double y) const { return {(x - offset_x) / scale_x, (y - offset_y) / scale_y}; }
};

struct ImageBatch {
  int S = 0, H = 0, W = 0;
  std::vector<float> images;  // [S, 3, H, W]
  std::vector<ImageTransform> transforms;
};

// Decodes one image to interleaved 8-bit RGB (alpha over white; 16-bit scaled to 8;
// grayscale replicated). Throws IoError naming the file when it cannot be decoded.
std::vector<uint8_t> decode_rgb8(const std::filesystem::path& path, int& width, int& height);

ImageBatch load_and_preprocess_images(const std::vector<std::filesystem::path>& paths,
                                      PreprocessMode mode = PreprocessMode::Crop, int target_size = 518);

}  // namespace vge::io
