#pragma once
// PNG files that carry their own metadata: tEXt chunks (keyword, Latin-1 text) placed right
// after IHDR, before the image data, where every PNG reader finds and ignores them (`identify
// -verbose`, Pillow's .text, exiftool show them). Depth PNGs record their scale this way and
// previews their range and units.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace vge::io {

using PngText = std::vector<std::pair<std::string, std::string>>;

// Encodes `image` (8- or 16-bit, 1 or 3 channels, BGR as OpenCV) with the chunks, written
// atomically. Throws IoError when encoding fails, Error for a keyword PNG does not allow
// (1-79 characters, no NUL).
void write_png_with_text(const std::filesystem::path& file, const cv::Mat& image, const PngText& text,
                         bool overwrite = false);

// The tEXt chunks before the image data, keyword -> text. Throws IoError when the file is
// not a PNG.
std::map<std::string, std::string> read_png_text(const std::filesystem::path& file);

}  // namespace vge::io
