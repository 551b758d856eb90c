#include "select/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"

namespace vge::select {

cv::Mat make_contact_sheet(const std::vector<SheetTile>& tiles, int cell_width, int columns) {
  const int n = int(tiles.size());
  if (n == 0) throw Error("contact sheet: no frames");
  cell_width = std::max(cell_width, 32);
  const int cell_h = cell_width * 3 / 4, label_h = std::max(16, cell_width / 10), pad = 4;
  if (columns <= 0) columns = int(std::ceil(std::sqrt(double(n))));
  const int rows = (n + columns - 1) / columns;
  const int w = columns * (cell_width + pad) + pad, h = rows * (cell_h + label_h + pad) + pad;
  cv::Mat sheet(h, w, CV_8UC3, cv::Scalar(32, 32, 32));
  const double font_scale = label_h / 26.0;
  for (int i = 0; i < n; ++i) {
    const int x0 = pad + (i % columns) * (cell_width + pad), y0 = pad + (i / columns) * (cell_h + label_h + pad);
    const cv::Mat& img = tiles[size_t(i)].image;
    if (!img.empty()) {
      // Letterbox: fit the whole frame into the cell, keep its aspect (frames may differ in size).
      const double s = std::min(double(cell_width) / img.cols, double(cell_h) / img.rows);
      const int tw = std::max(1, int(img.cols * s)), th = std::max(1, int(img.rows * s));
      cv::Mat small;
      cv::resize(img, small, {tw, th}, 0, 0, cv::INTER_AREA);
      small.copyTo(sheet(cv::Rect(x0 + (cell_width - tw) / 2, y0 + (cell_h - th) / 2, tw, th)));
    }
    cv::putText(sheet, tiles[size_t(i)].label, {x0 + 2, y0 + cell_h + label_h - 4}, cv::FONT_HERSHEY_SIMPLEX,
                font_scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return sheet;
}

void write_contact_sheet(const std::filesystem::path& path, const cv::Mat& sheet, bool overwrite) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), sheet, bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path.string() + ": cannot encode a contact sheet for this extension (use .png or .jpg)");
  io::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), overwrite);
}

}  // namespace vge::select
