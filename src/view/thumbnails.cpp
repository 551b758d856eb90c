#include "view/thumbnails.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "view/base64.h"

namespace vge::view {

std::optional<std::string> jpeg_thumbnail_data_uri(const std::filesystem::path& image, int max_width) {
  // IMREAD_COLOR: grayscale and 16-bit frames become 8-bit BGR, alpha is dropped.
  const cv::Mat m = cv::imread(image.string(), cv::IMREAD_COLOR);
  if (m.empty()) return std::nullopt;
  cv::Mat small = m;
  if (m.cols > max_width) {
    const int h = std::max(1, int(std::lround(double(m.rows) * max_width / m.cols)));
    cv::resize(m, small, cv::Size(max_width, h), 0, 0, cv::INTER_AREA);  // INTER_AREA: no aliasing when shrinking
  }
  std::vector<uint8_t> jpeg;
  if (!cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80})) return std::nullopt;
  return "data:image/jpeg;base64," + base64(jpeg.data(), jpeg.size());
}

}  // namespace vge::view
