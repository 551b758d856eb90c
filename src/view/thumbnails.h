#pragma once
// Frame thumbnails for the page: small JPEGs inlined as data: URIs, so the page needs no
// file beside it.
#include <filesystem>
#include <optional>
#include <string>

namespace vge::view {

// The image scaled to at most `max_width` pixels wide (never enlarged), JPEG quality 80, as
// "data:image/jpeg;base64,...". nullopt when the file cannot be read as an image.
std::optional<std::string> jpeg_thumbnail_data_uri(const std::filesystem::path& image, int max_width);

}  // namespace vge::view
