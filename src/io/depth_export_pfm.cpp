#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "io/atomic_file.h"
#include "io/depth_export.h"

namespace vge::io {

static_assert(std::endian::native == std::endian::little, "PFM is written with a negative (little-endian) scale");

void write_depth_pfm(const std::filesystem::path& file, const cv::Mat& depth, bool overwrite) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw Error(file.string() + ": depth map must be a non-empty single-channel float32 image");
  const std::string header = "Pf\n" + std::to_string(depth.cols) + " " + std::to_string(depth.rows) + "\n-1\n";
  AtomicFile out(file, overwrite);
  out.write(header);
  for (int y = depth.rows - 1; y >= 0; --y)  // PFM stores the bottom row first
    out.write(depth.ptr<float>(y), sizeof(float) * size_t(depth.cols));
  out.commit();
}

cv::Mat read_depth_pfm(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file.string() + ": cannot open");
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  if (magic == "PF") throw IoError(file.string() + ": colour PFM ('PF'); depth maps are greyscale ('Pf')");
  if (!in || magic != "Pf" || w <= 0 || h <= 0 || scale == 0)
    throw IoError(file.string() + ": not a greyscale PFM ('Pf', width, height, scale)");
  if (scale > 0) throw IoError(file.string() + ": big-endian PFM is not supported");
  in.get();  // the single whitespace byte that ends the header
  cv::Mat depth(h, w, CV_32FC1);
  for (int y = h - 1; y >= 0; --y)
    if (!in.read(reinterpret_cast<char*>(depth.ptr<float>(y)), std::streamsize(sizeof(float) * size_t(w))))
      throw IoError(file.string() + ": truncated PFM (expected " + std::to_string(w) + "x" + std::to_string(h) + " floats)");
  return depth;
}

}  // namespace vge::io
