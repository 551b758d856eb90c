// PLY export: binary little-endian layout, round trip, confidence filtering, reader errors.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "eval/eval_test_util.h"
#include "io/ply.h"

namespace vge::test {
namespace {

io::PointCloud ten_points() {
  io::PointCloud c;
  for (int i = 0; i < 10; ++i) {
    c.xyz.emplace_back(0.5f * i, -1.0f * i, 1e-3f * i);
    c.rgb.push_back({uint8_t(i), uint8_t(25 * i), 255});
    c.confidence.push_back(float(i + 1));  // 1..10
  }
  return c;
}

TEST(EvalIoPly, BinaryLayoutAndRoundTrip) {
  TempDir dir;
  const auto cloud = ten_points();
  io::write_ply(dir / "c.ply", cloud);
  const std::string bytes = read_text(dir / "c.ply");
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment written by vggt-edge\nelement vertex 10\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty float confidence\nend_header\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 10 * (12 + 3 + 4));  // packed records
  float y1;
  std::memcpy(&y1, bytes.data() + header.size() + 19 + 4, 4);  // point 1, y
  EXPECT_EQ(y1, -1.0f);

  const auto back = io::read_ply(dir / "c.ply");
  EXPECT_EQ(back.xyz, cloud.xyz);
  EXPECT_EQ(back.rgb, cloud.rgb);
  EXPECT_EQ(back.confidence, cloud.confidence);
}

TEST(EvalIoPly, XyzOnlyAndForeignPropertyTypes) {
  TempDir dir;
  io::PointCloud xyz;
  xyz.xyz = {{1, 2, 3}};
  io::write_ply(dir / "xyz.ply", xyz);
  const auto back = io::read_ply(dir / "xyz.ply");
  EXPECT_EQ(back.xyz, xyz.xyz);
  EXPECT_TRUE(back.rgb.empty());
  EXPECT_TRUE(back.confidence.empty());

  // Open3D-style: double coordinates, an extra property, a face element after the vertices.
  std::string f = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
                  "property double z\nproperty int tag\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  const double p[3] = {0.25, -4, 8};
  const int32_t tag = 7;
  f.append(reinterpret_cast<const char*>(p), 24).append(reinterpret_cast<const char*>(&tag), 4);
  write_text(dir / "o3d.ply", f);
  const auto o3d = io::read_ply(dir / "o3d.ply");
  ASSERT_EQ(o3d.size(), 1u);  // the face element's count must not be taken for the vertices'
  EXPECT_EQ(o3d.xyz[0], Eigen::Vector3f(0.25f, -4, 8));
}

TEST(EvalIoPly, ConfidenceThresholdAndPercentile) {
  const auto cloud = ten_points();
  const auto t = io::filter_by_confidence(cloud, io::ConfidenceFilter::threshold(7));
  ASSERT_EQ(t.size(), 4u);  // 7, 8, 9, 10: the threshold itself is kept
  EXPECT_EQ(t.confidence.front(), 7.0f);
  EXPECT_EQ(t.rgb.front(), cloud.rgb[6]);
  EXPECT_DOUBLE_EQ(io::confidence_percentile(cloud.confidence, 50), 5.5);  // numpy: between 5 and 6
  EXPECT_EQ(io::filter_by_confidence(cloud, io::ConfidenceFilter::percentile(50)).size(), 5u);
  EXPECT_EQ(io::filter_by_confidence(cloud, io::ConfidenceFilter::percentile(0)).size(), 10u);
  EXPECT_EQ(io::filter_by_confidence(cloud, io::ConfidenceFilter::percentile(100)).size(), 1u);
  EXPECT_EQ(io::filter_by_confidence(cloud, {}).size(), 10u);
  io::PointCloud no_conf;
  no_conf.xyz = {{0, 0, 0}};
  expect_error_containing([&] { io::filter_by_confidence(no_conf, io::ConfidenceFilter::threshold(1)); },
                          "no per-point confidence");
  expect_error_containing([&] { io::confidence_percentile(cloud.confidence, 101); }, "[0, 100]");
}

TEST(EvalIoPly, WriterRejectsMismatchedAttributes) {
  TempDir dir;
  auto cloud = ten_points();
  cloud.rgb.pop_back();
  expect_error_containing([&] { io::write_ply(dir / "bad.ply", cloud); }, "10 points but 9 colours");
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.ply"));
}

TEST(EvalIoPly, ReaderErrorsNameTheFile) {
  TempDir dir;
  write_text(dir / "ascii.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                "property float z\nend_header\n1 2 3\n");
  expect_error_containing([&] { io::read_ply(dir / "ascii.ply"); }, (dir / "ascii.ply").string() + ": PLY format 'ascii'");
  write_text(dir / "short.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                                "property float y\nproperty float z\nend_header\n123456789012");
  expect_error_containing([&] { io::read_ply(dir / "short.ply"); }, "truncated: header promises 2 vertices");
  write_text(dir / "junk.ply", "hello");
  expect_error_containing([&] { io::read_ply(dir / "junk.ply"); }, "not a PLY file");
  expect_error_containing([&] { io::read_ply(dir / "none.ply"); }, "cannot open");
}

// The audit's finding: "element vertex" is the file's word. 1537228672809129302 vertices of 12
// bytes is 2^64 + 8 bytes, which wrapped to 8 and passed the truncation check; the reader then
// read far past the file's bytes.
TEST(EvalIoPly, AVertexCountWhoseSizeOverflowsIsTruncation) {
  TempDir dir;
  write_text(dir / "wrap.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1537228672809129302\n"
                               "property float x\nproperty float y\nproperty float z\nend_header\n123456789012");
  expect_error_containing([&] { io::read_ply(dir / "wrap.ply"); },
                          (dir / "wrap.ply").string() + ": truncated: header promises 1537228672809129302 vertices");
}

// The audit's finding: a colour of a wider type converted to uint8_t wrapped (ushort 300) or
// was undefined behaviour (float -1, 1e10, NaN). Such colours are refused with their vertex.
TEST(EvalIoPly, AColourOutsideAByteIsRefusedNotWrapped) {
  const auto cloud_with_red = [](const std::string& type, const std::string& red_bytes) {
    std::string f = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                    "property float z\nproperty " + type + " red\nproperty " + type + " green\nproperty " + type +
                    " blue\nend_header\n";
    const size_t n = red_bytes.size();
    for (int v = 0; v < 2; ++v) {
      f.append(12, '\0');
      f += v == 0 ? std::string(n, '\0') : red_bytes;  // vertex 0 black, vertex 1 the red under test
      f.append(2 * n, '\0');
    }
    return io::parse_ply(f, "colours.ply");
  };
  const auto bytes = [](auto v) { return std::string(reinterpret_cast<const char*>(&v), sizeof v); };
  EXPECT_EQ(cloud_with_red("ushort", bytes(uint16_t(255))).rgb[1], (std::array<uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(cloud_with_red("float", bytes(12.0f)).rgb[1], (std::array<uint8_t, 3>{12, 0, 0}));
  expect_error_containing([&] { cloud_with_red("ushort", bytes(uint16_t(300))); },
                          "colours.ply: vertex 1: red 300 is outside 0..255");
  expect_error_containing([&] { cloud_with_red("float", bytes(-1.0f)); }, "vertex 1: red -1 is outside 0..255");
  expect_error_containing([&] { cloud_with_red("double", bytes(1e10)); }, "vertex 1: red 1e+10 is outside");
  expect_error_containing([&] { cloud_with_red("float", bytes(std::numeric_limits<float>::quiet_NaN())); },
                          "vertex 1: red nan is outside");
}

}  // namespace
}  // namespace vge::test
