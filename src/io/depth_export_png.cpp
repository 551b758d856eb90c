#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/depth_export.h"

namespace vge::io {

namespace {

// PNG's CRC-32 (ISO 3309, the PNG specification's sample code).
uint32_t png_crc(const unsigned char* data, size_t n, uint32_t crc = 0xffffffffu) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

void put_be32(std::vector<unsigned char>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

uint32_t get_be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

constexpr size_t kSignature = 8;
constexpr size_t kAfterIhdr = kSignature + 4 + 4 + 13 + 4;  // IHDR is always the first chunk, 13 bytes

std::vector<unsigned char> text_chunk(const std::string& keyword, const std::string& text) {
  std::vector<unsigned char> body = {'t', 'E', 'X', 't'};
  body.insert(body.end(), keyword.begin(), keyword.end());
  body.push_back(0);
  body.insert(body.end(), text.begin(), text.end());
  std::vector<unsigned char> chunk;
  put_be32(chunk, uint32_t(body.size() - 4));
  chunk.insert(chunk.end(), body.begin(), body.end());
  put_be32(chunk, png_crc(body.data(), body.size()) ^ 0xffffffffu);
  return chunk;
}

}  // namespace

DepthPngReport write_depth_png_mm(const std::filesystem::path& file, const cv::Mat& depth_m, bool overwrite) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1)
    throw Error(file.string() + ": depth map must be a non-empty single-channel float32 image");
  DepthPngReport report;
  cv::Mat mm(depth_m.size(), CV_16UC1);
  for (int y = 0; y < depth_m.rows; ++y)
    for (int x = 0; x < depth_m.cols; ++x) {
      const float d = depth_m.at<float>(y, x);
      const double v = std::round(double(d) * kDepthPngUnitsPerMetre);
      uint16_t out = 0;
      if (!std::isfinite(d) || d <= 0) ++report.invalid;
      else if (v > 65535.0 || v < 1.0) ++report.out_of_range;  // 0 would read as "no depth"
      else { out = uint16_t(v); ++report.valid; }
      mm.at<uint16_t>(y, x) = out;
    }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", mm, png) || png.size() < kAfterIhdr) throw IoError(file.string() + ": PNG encoding failed");
  const auto chunk = text_chunk(kDepthScaleKeyword, std::to_string(int(kDepthPngUnitsPerMetre)));
  png.insert(png.begin() + kAfterIhdr, chunk.begin(), chunk.end());
  AtomicFile out(file, overwrite);
  out.write(png.data(), png.size());
  out.commit();
  return report;
}

cv::Mat read_depth_png(const std::filesystem::path& file, double fallback_units_per_metre, double* units_per_metre) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file.string() + ": cannot open");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < kSignature || std::memcmp(bytes.data(), sig, 8) != 0) throw IoError(file.string() + ": not a PNG");
  double scale = fallback_units_per_metre;
  for (size_t pos = kSignature; pos + 12 <= bytes.size();) {
    const uint32_t len = get_be32(&bytes[pos]);
    if (pos + 12 + len > bytes.size()) break;
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (type == "tEXt") {
      const std::string body(reinterpret_cast<const char*>(&bytes[pos + 8]), len);
      const auto nul = body.find('\0');
      if (nul != std::string::npos && body.substr(0, nul) == kDepthScaleKeyword) {
        try {
          scale = std::stod(body.substr(nul + 1));
        } catch (const std::exception&) {
          throw IoError(file.string() + ": unreadable depth_scale '" + body.substr(nul + 1) + "'");
        }
        if (!(scale > 0)) throw IoError(file.string() + ": depth_scale must be positive");
      }
    }
    if (type == "IDAT" || type == "IEND") break;  // tEXt before the image data is where we write it
    pos += 12 + len;
  }
  const cv::Mat raw = cv::imdecode(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.empty() || raw.type() != CV_16UC1) throw IoError(file.string() + ": not a 16-bit single-channel PNG");
  cv::Mat metres;
  raw.convertTo(metres, CV_32F, 1.0 / scale);
  if (units_per_metre) *units_per_metre = scale;
  return metres;
}

}  // namespace vge::io
