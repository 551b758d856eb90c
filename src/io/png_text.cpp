#include "io/png_text.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"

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
  if (keyword.empty() || keyword.size() > 79 || keyword.find('\0') != std::string::npos)
    throw Error("PNG text keyword '" + keyword + "': must be 1-79 characters without NUL");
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

void write_png_with_text(const std::filesystem::path& file, const cv::Mat& image, const PngText& text, bool overwrite) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png) || png.size() < kAfterIhdr) throw IoError(file.string() + ": PNG encoding failed");
  std::vector<unsigned char> chunks;
  for (const auto& [key, value] : text) {
    const auto c = text_chunk(key, value);
    chunks.insert(chunks.end(), c.begin(), c.end());
  }
  png.insert(png.begin() + kAfterIhdr, chunks.begin(), chunks.end());
  AtomicFile out(file, overwrite);
  out.write(png.data(), png.size());
  out.commit();
}

std::map<std::string, std::string> read_png_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file.string() + ": cannot open");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < kSignature || std::memcmp(bytes.data(), sig, 8) != 0) throw IoError(file.string() + ": not a PNG");
  std::map<std::string, std::string> text;
  for (size_t pos = kSignature; pos + 12 <= bytes.size();) {
    const uint32_t len = get_be32(&bytes[pos]);
    if (len > bytes.size() - pos - 12) break;
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (type == "tEXt") {
      const std::string body(reinterpret_cast<const char*>(&bytes[pos + 8]), len);
      const auto nul = body.find('\0');
      if (nul != std::string::npos) text.emplace(body.substr(0, nul), body.substr(nul + 1));
    }
    if (type == "IDAT" || type == "IEND") break;  // tEXt before the image data is where we write it
    pos += 12 + len;
  }
  return text;
}

}  // namespace vge::io
