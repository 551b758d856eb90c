// COLMAP binary models: the byte layout COLMAP reads (checked by hand here, and by
// COLMAP itself in tests/cli/test_colmap_tool.cpp), write -> read round trips with odd
// sizes and values, binary and text giving the same model, errors naming file and byte,
// and the shared-camera option.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include <Eigen/Geometry>

#include "eval/eval_test_util.h"
#include "io/colmap.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

io::WorldToCamera pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  io::WorldToCamera p;
  p.T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  p.T.translation() = t;
  return p;
}

// Odd everything: 1x1 and 641x479 images, three camera models (4, 12 and 4 parameters),
// names of length 1 and with spaces and UTF-8, an image with no points, a point with no
// track, an untriangulated observation, extreme and signed-zero doubles.
io::ColmapModel odd_model() {
  io::ColmapModel m;
  m.cameras = {{7, "PINHOLE", 641, 479, {500.25, 499.75, 320.5, 239.5}},
               {2, "THIN_PRISM_FISHEYE", 1, 1, {1e300, -0.0, 4.9e-324, 1, 2, 3, 4, 5, 6, 7, 8, 9}},
               {3, "SIMPLE_RADIAL", 3, 5, {1.5, 1.5, 2.5, -0.125}}};
  m.images = {{1, pose(0.3, {1, 2, 3}, {0.1, -0.2, 0.3}), 7, "a", {}},
              {12, pose(-2.9, {0, 1, 0}, {1e-9, 5, -7}), 2, "dir/frame 001 é.png",
               {{0.5, 0.25, 5}, {640.75, 478.5, -1}, {-3, 1e6, 9}}},
              {3, pose(0, {0, 0, 1}, {0, 0, 0}), 3, "odd_length_name_", {{1, 2, 5}}}};
  io::ColmapPoint3D p5, p9, lonely;
  p5.id = 5;
  p5.xyz = {1, -2, 3.25};
  p5.rgb = {255, 0, 17};
  p5.error = 0.75;
  p5.track = {{12, 0}, {3, 0}};
  p9.id = 9;
  p9.xyz = {-0.0, 1e-310, -1e308};
  p9.track = {{12, 2}};
  lonely.id = 4000000000ull;  // beyond 32 bits: COLMAP's point ids are 64-bit
  m.points = {p5, p9, lonely};
  return m;
}

void expect_same_bits(double a, double b, const std::string& what) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": " << a << " vs " << b;
}

void expect_same_model(const io::ColmapModel& a, const io::ColmapModel& b, double pose_tol) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_EQ(a.cameras[i].id, b.cameras[i].id);
    EXPECT_EQ(a.cameras[i].model, b.cameras[i].model);
    EXPECT_EQ(a.cameras[i].width, b.cameras[i].width);
    EXPECT_EQ(a.cameras[i].height, b.cameras[i].height);
    ASSERT_EQ(a.cameras[i].params.size(), b.cameras[i].params.size());
    for (size_t k = 0; k < a.cameras[i].params.size(); ++k)
      expect_same_bits(a.cameras[i].params[k], b.cameras[i].params[k], "camera parameter");
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].id, b.images[i].id);
    EXPECT_EQ(a.images[i].camera_id, b.images[i].camera_id);
    EXPECT_EQ(a.images[i].name, b.images[i].name);
    EXPECT_LT((a.images[i].pose.T.matrix() - b.images[i].pose.T.matrix()).cwiseAbs().maxCoeff(), pose_tol);
    ASSERT_EQ(a.images[i].points2d.size(), b.images[i].points2d.size());
    for (size_t k = 0; k < a.images[i].points2d.size(); ++k) {
      expect_same_bits(a.images[i].points2d[k].x, b.images[i].points2d[k].x, "x");
      expect_same_bits(a.images[i].points2d[k].y, b.images[i].points2d[k].y, "y");
      EXPECT_EQ(a.images[i].points2d[k].point3d_id, b.images[i].points2d[k].point3d_id);
    }
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].id, b.points[i].id);
    for (int k = 0; k < 3; ++k) expect_same_bits(a.points[i].xyz[k], b.points[i].xyz[k], "xyz");
    EXPECT_EQ(a.points[i].rgb, b.points[i].rgb);
    expect_same_bits(a.points[i].error, b.points[i].error, "error");
    EXPECT_EQ(a.points[i].track, b.points[i].track);
  }
}

TEST(EvalIoColmapBinary, RoundTripWithOddSizesIsExact) {
  TempDir dir;
  const auto m = odd_model();
  io::write_colmap_model(dir / "m", m, false, io::ColmapFormat::Binary);
  EXPECT_FALSE(fs::exists(dir / "m" / "cameras.txt"));
  const auto back = io::read_colmap_model(dir / "m");
  // Poses go through a quaternion: exact to rounding.
  expect_same_model(m, back, 1e-15);
  // Sizes by COLMAP's layout: cameras 8 + (24 + 8 * params) each.
  EXPECT_EQ(fs::file_size(dir / "m" / "cameras.bin"), 8u + (24 + 32) + (24 + 96) + (24 + 32));
  // images: 8 + per image (4 + 56 + 4 + 8 = 72) + name + 1 + 24 per point.
  EXPECT_EQ(fs::file_size(dir / "m" / "images.bin"),
            8u + (72 + 1 + 1) + (72 + std::string("dir/frame 001 é.png").size() + 1 + 72) + (72 + 16 + 1 + 24));
  // points: 8 + per point 8 + 24 + 3 + 8 + 8 + 8 per element.
  EXPECT_EQ(fs::file_size(dir / "m" / "points3D.bin"), 8u + 3 * 51 + 8 * 3);
}

TEST(EvalIoColmapBinary, CamerasBinIsColmapsLayout) {
  TempDir dir;
  io::ColmapModel m;
  m.cameras = {{3, "PINHOLE", 641, 479, {1, 2, 3, 4}}};
  io::write_colmap_model(dir.path(), m, false, io::ColmapFormat::Binary);
  const std::string b = read_text(dir / "cameras.bin");
  ASSERT_EQ(b.size(), 64u);
  uint64_t count, w, h;
  uint32_t id;
  int32_t model;
  double params[4];
  std::memcpy(&count, &b[0], 8);
  std::memcpy(&id, &b[8], 4);
  std::memcpy(&model, &b[12], 4);
  std::memcpy(&w, &b[16], 8);
  std::memcpy(&h, &b[24], 8);
  std::memcpy(params, &b[32], 32);
  EXPECT_EQ(count, 1u);
  EXPECT_EQ(id, 3u);
  EXPECT_EQ(model, 1);  // PINHOLE
  EXPECT_EQ(w, 641u);
  EXPECT_EQ(h, 479u);
  EXPECT_EQ(params[3], 4.0);
}

TEST(EvalIoColmapBinary, TextAndBinaryOfOneModelReadTheSame) {
  TempDir dir;
  auto m = odd_model();
  // The text reader refuses subnormals (strtod reports them as a range error).
  m.cameras[1].params[2] = 5e-300;
  m.points[1].xyz[1] = 1e-300;
  io::write_colmap_model(dir / "m", m, false, io::ColmapFormat::Both);
  for (const char* f : {"cameras", "images", "points3D"}) {
    EXPECT_TRUE(fs::exists(dir / "m" / (std::string(f) + ".txt"))) << f;
    EXPECT_TRUE(fs::exists(dir / "m" / (std::string(f) + ".bin"))) << f;
  }
  expect_same_model(io::read_colmap_model_text(dir / "m"), io::read_colmap_model_binary(dir / "m"), 1e-15);
}

TEST(EvalIoColmapBinary, MalformedFilesNameFileAndByte) {
  TempDir dir;
  io::write_colmap_model(dir.path(), odd_model(), false, io::ColmapFormat::Binary);
  const std::string images = read_text(dir / "images.bin");
  write_text(dir / "images.bin", images.substr(0, images.size() - 5));
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, (dir / "images.bin").string() + ": byte ");

  // A count larger than the file can hold is refused before anything is allocated for it.
  std::string huge = images;
  const uint64_t n = uint64_t(1) << 60;
  std::memcpy(&huge[0], &n, 8);
  write_text(dir / "images.bin", huge);
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, "image count 1152921504606846976 is more than");

  write_text(dir / "images.bin", images + "x");
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, "1 bytes after the last record");

  write_text(dir / "images.bin", images);
  std::string cams = read_text(dir / "cameras.bin");
  const int32_t bad_model = 99;
  std::memcpy(&cams[12], &bad_model, 4);
  write_text(dir / "cameras.bin", cams);
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, "unknown camera model id 99");
}

TEST(EvalIoColmapBinary, ImageOfAnUnknownCameraIsAnError) {
  TempDir dir;
  auto m = odd_model();
  m.images[1].camera_id = 42;
  io::write_colmap_model(dir.path(), m, false, io::ColmapFormat::Binary);
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, "camera id 42 is not in cameras.bin");
}

TEST(EvalIoColmapBinary, FormatNamesAndFiles) {
  EXPECT_EQ(io::parse_colmap_format("both"), io::ColmapFormat::Both);
  EXPECT_THROW(io::parse_colmap_format("bin"), UsageError);
  EXPECT_EQ(io::colmap_file_names(io::ColmapFormat::Binary),
            (std::vector<std::string>{"cameras.bin", "images.bin", "points3D.bin"}));
  EXPECT_EQ(io::colmap_file_names(io::ColmapFormat::Both).size(), 6u);
}

io::CameraToWorld at(double x) {
  io::CameraToWorld p;
  p.T.translation() = Eigen::Vector3d(x, 0, 0);
  return p;
}

// Shared camera: one per distinct image size, the mean of its frames' intrinsics.
TEST(EvalIoColmapBinary, SharedCameraIsOnePerImageSize) {
  const std::vector<io::ColmapExportFrame> frames = {{"a.png", 640, 480, {500, 502, 320, 240}, at(0)},
                                                     {"b.png", 640, 480, {510, 508, 320, 240}, at(1)},
                                                     {"c.png", 480, 640, {400, 400, 240, 320}, at(2)}};
  const auto shared = io::make_colmap_model(frames, {}, true);
  ASSERT_EQ(shared.cameras.size(), 2u);
  EXPECT_EQ(shared.cameras[0].params, (std::vector<double>{505, 505, 320, 240}));
  EXPECT_EQ(shared.cameras[1].width, 480);
  EXPECT_EQ(shared.images[0].camera_id, 1u);
  EXPECT_EQ(shared.images[1].camera_id, 1u);
  EXPECT_EQ(shared.images[2].camera_id, 2u);
  const auto own = io::make_colmap_model(frames);
  ASSERT_EQ(own.cameras.size(), 3u);
  EXPECT_EQ(own.images[1].camera_id, 2u);
}

}  // namespace
}  // namespace vge::test
