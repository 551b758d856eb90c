// COLMAP text models: export -> read round trip, the on-disk convention
// (world-to-camera, qw first), ETH3D-style inputs and errors naming file:line.
#include <gtest/gtest.h>

#include <sstream>

#include <Eigen/Geometry>

#include "eval/eval_test_util.h"
#include "io/colmap.h"

namespace vge::test {
namespace {

io::CameraToWorld camera_at(const Eigen::Vector3d& c, double yaw_deg) {
  io::CameraToWorld p;
  p.T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T.translation() = c;
  return p;
}

std::vector<io::ColmapExportFrame> two_frames() {
  return {{"frame_000.png", 640, 480, {535.4, 539.2, 320.1, 247.6}, camera_at({1, 2, 3}, 90)},
          {"frame_001.png", 640, 480, {530.0, 531.0, 319.0, 240.0}, camera_at({-1, 0, 0.5}, -30)}};
}

TEST(EvalIoColmap, ExportRoundTripsThroughTheReader) {
  io::PointCloud cloud;
  cloud.xyz = {{0.5f, -1.25f, 3.0f}, {1, 2, 3}};
  cloud.rgb = {{{255, 0, 10}}, {{1, 2, 3}}};
  const auto model = io::make_colmap_model(two_frames(), cloud);
  TempDir dir;
  io::write_colmap_model(dir / "sparse", model);
  const auto back = io::read_colmap_model(dir / "sparse");
  ASSERT_EQ(back.cameras.size(), 2u);
  EXPECT_EQ(back.cameras[0].model, "PINHOLE");
  EXPECT_EQ(back.cameras[1].params, (std::vector<double>{530.0, 531.0, 319.0, 240.0}));
  EXPECT_EQ(back.cameras[0].width, 640);
  ASSERT_EQ(back.images.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.images[i].name, two_frames()[i].name);
    EXPECT_EQ(back.images[i].camera_id, i + 1);
    const auto c2w = io::to_camera_to_world(back.images[i].pose);
    EXPECT_LT((c2w.T.matrix() - two_frames()[i].pose.T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  }
  ASSERT_EQ(back.points.size(), 2u);
  EXPECT_EQ(back.points[0].xyz, Eigen::Vector3d(0.5, -1.25, 3.0));
  EXPECT_EQ(back.points[0].rgb, (std::array<uint8_t, 3>{255, 0, 10}));
}

TEST(EvalIoColmap, ImagesTxtIsWorldToCameraScalarFirst) {
  TempDir dir;
  io::write_colmap_model(dir.path(), io::make_colmap_model({two_frames()[0]}));
  // Parse the file by hand, independent of our reader.
  std::istringstream text(read_text(dir / "images.txt"));
  std::string line;
  while (std::getline(text, line) && line[0] == '#') {
  }
  std::istringstream ss(line);
  int id, cam;
  double qw, qx, qy, qz, tx, ty, tz;
  std::string name;
  ss >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cam >> name;
  // Camera-to-world: 90 deg about z at (1,2,3). World-to-camera: -90 deg, t = -R^T c.
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(qw, s, 1e-15);
  EXPECT_NEAR(qz, -s, 1e-15);
  EXPECT_NEAR(qx, 0, 1e-15);
  const Eigen::Vector3d t = -(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(tx, t.x(), 1e-15);
  EXPECT_NEAR(ty, t.y(), 1e-15);
  EXPECT_NEAR(tz, t.z(), 1e-15);
  EXPECT_EQ(name, "frame_000.png");
  std::getline(text, line);
  EXPECT_EQ(line, "");  // the POINTS2D line is present, and empty
}

TEST(EvalIoColmap, ReadsEth3dStyleModels) {
  TempDir dir;
  write_text(dir / "cameras.txt",
             "# Camera list\n0 THIN_PRISM_FISHEYE 6048 4032 3411.42 3410.02 3041.29 2014.07 0.21 0.21 0.0 0.0 0.0 0.0 0.0 "
             "0.0\n1 PINHOLE 100 50 50 50 50 25\n");
  write_text(dir / "images.txt",
             "# Image list\n"
             "7 1 0 0 0 0.5 0 0 0 dslr_images_undistorted/DSC 0286.JPG\n"
             "10.0 20.0 3 5.5 6.5 -1\n"
             "3 0.7071067811865476 0 0.7071067811865476 0 0 0 1 1 b.jpg\n"
             "\n");
  write_text(dir / "points3D.txt", "3 1.0 2.0 3.0 10 20 30 0.5 7 0 7 1\n");
  const auto m = io::read_colmap_model(dir.path());
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[0].params.size(), 12u);
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].name, "dslr_images_undistorted/DSC 0286.JPG");  // names may hold spaces
  ASSERT_EQ(m.images[0].points2d.size(), 2u);
  EXPECT_EQ(m.images[0].points2d[0].point3d_id, 3);
  EXPECT_EQ(m.images[0].points2d[1].point3d_id, -1);
  EXPECT_TRUE(m.images[1].points2d.empty());
  EXPECT_LT((m.images[0].pose.centre() - Eigen::Vector3d(-0.5, 0, 0)).norm(), 1e-15);  // C = -R^T t
  ASSERT_EQ(m.points.size(), 1u);
  EXPECT_EQ(m.points[0].track.size(), 2u);

  // Sorted by name, camera-to-world.
  std::vector<std::string> names;
  const auto traj = io::colmap_trajectory(m, &names);
  EXPECT_EQ(names[0], "b.jpg");
  // R = 90 deg about y, t = (0,0,1): C = -R^T t = (1,0,0).
  EXPECT_LT((traj.poses[0].centre() - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

// tools/fuzz.sh's finding: fields() splits on any whitespace (\v, \f too) but the name was
// looked for after nine fields split on spaces and tabs only: with a \v before the name there
// was no tenth field there, and substr(npos) threw std::out_of_range ("internal error").
TEST(EvalIoColmap, ImageLinesSplitOnAnyWhitespaceAsTheirFieldsDo) {
  TempDir dir;
  write_text(dir / "cameras.txt", "1 PINHOLE 10 10 5 5 5 5\n");
  write_text(dir / "images.txt", "1 1 0 0 0 0 0 0 1\va b.png\f\n\n2 1 0 0 0 0 0 0\v1 c.png\n\n");
  const auto m = io::read_colmap_model(dir.path());
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].name, "a b.png");
  EXPECT_EQ(m.images[1].name, "c.png");
}

struct BadModel {
  const char* name;
  const char* cameras;
  const char* images;
  const char* message;
};
void PrintTo(const BadModel& b, std::ostream* os) { *os << b.name; }
class EvalIoColmapBad : public ::testing::TestWithParam<BadModel> {};

TEST_P(EvalIoColmapBad, ErrorNamesFileAndLine) {
  TempDir dir;
  write_text(dir / "cameras.txt", GetParam().cameras);
  write_text(dir / "images.txt", GetParam().images);
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, (dir / GetParam().message).string());
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, EvalIoColmapBad,
    ::testing::Values(
        BadModel{"pinhole_with_3_params", "# c\n1 PINHOLE 10 10 5 5 5\n", "", "cameras.txt:2: camera model PINHOLE takes 4"},
        BadModel{"unknown_camera_id", "1 PINHOLE 10 10 5 5 5 5\n", "1 1 0 0 0 0 0 0 2 a.png\n\n",
                 "images.txt:1: camera id 2 is not in cameras.txt"},
        BadModel{"short_image_line", "1 PINHOLE 10 10 5 5 5 5\n", "1 1 0 0 0 0 0 0 1\n\n", "images.txt:1: expected"},
        BadModel{"zero_quaternion", "1 PINHOLE 10 10 5 5 5 5\n", "1 0 0 0 0 0 0 0 1 a.png\n\n",
                 "images.txt:1: quaternion QW QX QY QZ is zero"},
        BadModel{"missing_points2d_line", "1 PINHOLE 10 10 5 5 5 5\n", "1 1 0 0 0 0 0 0 1 a.png",
                 "images.txt:1: image 1 has no POINTS2D line"},
        BadModel{"bad_points2d", "1 PINHOLE 10 10 5 5 5 5\n", "1 1 0 0 0 0 0 0 1 a.png\n1 2\n",
                 "images.txt:2: POINTS2D line must hold"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(EvalIoColmap, MissingFolderOrFileIsNamed) {
  expect_error_containing([] { io::read_colmap_model("/nonexistent/sparse"); }, "/nonexistent/sparse: not a COLMAP");
  TempDir dir;
  expect_error_containing([&] { io::read_colmap_model(dir.path()); }, (dir / "cameras.txt").string() + ": cannot open");
}

}  // namespace
}  // namespace vge::test
