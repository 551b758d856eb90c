// Depth exports: 16-bit millimetre PNG with its scale chunk, and float32 PFM.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <zlib.h>

#include <opencv2/imgcodecs.hpp>

#include "eval/eval_test_util.h"
#include "io/depth_export.h"

namespace vge::test {
namespace {

cv::Mat sample_depth() {
  cv::Mat d(3, 4, CV_32FC1);
  const float v[12] = {0.5f, 1.2344f, 2.0f, 65.535f, std::numeric_limits<float>::quiet_NaN(), -1.0f,
                       0.0f, 70.0f,   3.25f, 0.0004f, 10.0f, std::numeric_limits<float>::infinity()};
  std::memcpy(d.data, v, sizeof v);
  return d;
}

uint32_t be32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
         uint8_t(s[at + 3]);
}

TEST(EvalIoDepth, MillimetrePngRoundTrip) {
  TempDir dir;
  const auto report = io::write_depth_png_mm(dir / "d.png", sample_depth());
  EXPECT_EQ(report.valid, 6u);         // 0.5 1.2344 2 65.535 3.25 10
  EXPECT_EQ(report.invalid, 4u);       // NaN, -1, 0, inf
  EXPECT_EQ(report.out_of_range, 2u);  // 70 m, 0.4 mm
  double scale = 0;
  const cv::Mat back = io::read_depth_png(dir / "d.png", 5000.0, &scale);
  EXPECT_EQ(scale, 1000.0);  // from the file's chunk, not the fallback
  const float want[12] = {0.5f, 1.234f, 2.0f, 65.535f, 0, 0, 0, 0, 3.25f, 0.0f, 10.0f, 0};
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(back.at<float>(i / 4, i % 4), want[i], 1e-6) << i;

  // Any PNG reader sees a plain 16-bit image in millimetres.
  const cv::Mat raw = cv::imread((dir / "d.png").string(), cv::IMREAD_ANYDEPTH);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 1234);
  EXPECT_EQ(raw.at<uint16_t>(0, 3), 65535);
}

TEST(EvalIoDepth, ScaleChunkIsAValidPngTextChunk) {
  TempDir dir;
  io::write_depth_png_mm(dir / "d.png", sample_depth());
  const std::string png = read_text(dir / "d.png");
  const size_t at = png.find("tEXt");
  ASSERT_NE(at, std::string::npos);
  const uint32_t len = be32(png, at - 4);
  EXPECT_EQ(png.substr(at + 4, len), std::string("depth_scale\0" "1000", 16));
  const uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(png.data() + at), len + 4));
  EXPECT_EQ(be32(png, at + 4 + len), crc);
  EXPECT_LT(at, png.find("IDAT"));  // before the image data
}

TEST(EvalIoDepth, PngWithoutChunkUsesTheFallbackScale) {
  TempDir dir;
  cv::Mat tum(2, 2, CV_16UC1, cv::Scalar(5000));  // TUM depth PNGs: 5000 units per metre
  cv::imwrite((dir / "tum.png").string(), tum);
  double scale = 0;
  const cv::Mat m = io::read_depth_png(dir / "tum.png", 5000.0, &scale);
  EXPECT_EQ(scale, 5000.0);
  EXPECT_FLOAT_EQ(m.at<float>(1, 1), 1.0f);
}

TEST(EvalIoDepth, PfmRoundTripIsExactAndBottomRowFirst) {
  TempDir dir;
  const cv::Mat d = sample_depth();
  io::write_depth_pfm(dir / "d.pfm", d);
  const std::string bytes = read_text(dir / "d.pfm");
  const std::string header = "Pf\n4 3\n-1\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 12 * 4);
  float first;
  std::memcpy(&first, bytes.data() + header.size(), 4);
  EXPECT_EQ(first, d.at<float>(2, 0));  // PFM stores the bottom row first
  const cv::Mat back = io::read_depth_pfm(dir / "d.pfm");
  ASSERT_EQ(back.size(), d.size());
  EXPECT_EQ(std::memcmp(back.data, d.data, 12 * sizeof(float)), 0);  // NaN and inf included, bit for bit
}

TEST(EvalIoDepth, BadInputsAreRejected) {
  TempDir dir;
  expect_error_containing([&] { io::write_depth_png_mm(dir / "x.png", cv::Mat(2, 2, CV_8UC1)); }, "float32");
  write_text(dir / "big.pfm", "Pf\n2 2\n1\n");
  expect_error_containing([&] { io::read_depth_pfm(dir / "big.pfm"); }, "big-endian");
  write_text(dir / "short.pfm", "Pf\n2 2\n-1\nabc");
  expect_error_containing([&] { io::read_depth_pfm(dir / "short.pfm"); }, (dir / "short.pfm").string() + ": truncated");
  write_text(dir / "x.png", "not a png");
  expect_error_containing([&] { io::read_depth_png(dir / "x.png"); }, "not a PNG");
}

}  // namespace
}  // namespace vge::test
