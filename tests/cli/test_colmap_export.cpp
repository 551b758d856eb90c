// reconstruct's COLMAP export on a scene with known geometry (synthetic_scene.h): every
// observation reprojects onto its pixel within the stated tolerance with the cameras
// written, points have several observations, depth that disagrees makes none, the shared
// camera, the track head as the source, and the warning for a non-positive focal length.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "cli/synthetic_scene.h"
#include "eval/eval_test_util.h"
#include "io/colmap.h"
#include "pipeline/colmap_export.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

struct Exported {
  io::ColmapModel model;
  nlohmann::json report;
  std::vector<std::string> warnings;
};

Exported export_scene(const SyntheticScene& sc, const fs::path& dir, pipeline::ColmapOptions o = {}) {
  const auto maps = pipeline::world_point_maps(sc.out, sc.frames, pipeline::PointSource::DepthUnprojection);
  Exported e;
  const auto sum = pipeline::write_colmap_export(dir, sc.out, sc.batch, sc.frames, maps, 1.0, o,
                                                 [&](const std::string& w) { e.warnings.push_back(w); });
  e.model = io::read_colmap_model(dir / "colmap");
  e.report = sum.report;
  return e;
}

// Reprojects every observation with the model's own cameras and poses (independently of
// the exporter's code) and checks the model's bookkeeping: ids, indices, one observation
// of a point per image. Returns the largest reprojection error in model pixels (the
// synthetic frames are at half the original resolution).
double check_observations(const io::ColmapModel& m) {
  std::map<uint32_t, const io::ColmapCamera*> cams;
  for (const auto& c : m.cameras) cams[c.id] = &c;
  std::map<uint32_t, const io::ColmapImage*> images;
  for (const auto& im : m.images) images[im.id] = &im;
  double worst = 0;
  for (const auto& p : m.points) {
    EXPECT_GE(p.track.size(), 2u) << "point " << p.id;
    std::set<uint32_t> seen_in;
    double error_sum = 0;
    for (const auto& [image_id, idx] : p.track) {
      EXPECT_TRUE(seen_in.insert(image_id).second) << "point " << p.id << " observed twice in image " << image_id;
      const auto& im = *images.at(image_id);
      const auto& obs = im.points2d.at(idx);
      EXPECT_EQ(obs.point3d_id, int64_t(p.id));
      const auto& k = cams.at(im.camera_id)->params;  // PINHOLE fx fy cx cy
      const Eigen::Vector3d c = im.pose.T * p.xyz;
      EXPECT_GT(c.z(), 0);
      const double dx = k[0] * c.x() / c.z() + k[2] - obs.x, dy = k[1] * c.y() / c.z() + k[3] - obs.y;
      const double e = std::hypot(dx, dy);
      worst = std::max(worst, e * 0.5);
      error_sum += e;
      EXPECT_GE(obs.x, 0);
      EXPECT_LT(obs.x, cams.at(im.camera_id)->width);
    }
    EXPECT_NEAR(p.error, error_sum / double(p.track.size()), 1e-9) << "ERROR is the mean reprojection error";
  }
  for (const auto& im : m.images)
    for (size_t i = 0; i < im.points2d.size(); ++i) EXPECT_GE(im.points2d[i].point3d_id, 1);
  return worst;
}

size_t observations(const io::ColmapModel& m) {
  size_t n = 0;
  for (const auto& p : m.points) n += p.track.size();
  return n;
}

TEST(ColmapExport, PointMapObservationsReprojectWithinTolerance) {
  TempDir dir;
  const auto sc = synthetic_scene();
  const auto e = export_scene(sc, dir.path());
  ASSERT_GT(e.model.points.size(), 20u);
  EXPECT_EQ(e.report["observations_from"], "point maps");
  EXPECT_LE(check_observations(e.model), pipeline::kColmapMaxReprojectionErrorModelPx);
  // Perfect depth: the points lie on the scene and most are seen by all three frames.
  const double mean_track = double(observations(e.model)) / double(e.model.points.size());
  EXPECT_GT(mean_track, 2.5);
  EXPECT_DOUBLE_EQ(e.report["mean_track_length"].get<double>(), mean_track);
  for (const auto& p : e.model.points) {
    const double on_wall = std::abs(p.xyz.z() - kWallZ), on_sphere = std::abs((p.xyz - kSphereCentre).norm() - kSphereRadius);
    EXPECT_LT(std::min(on_wall, on_sphere), 1e-3) << p.xyz.transpose();
  }
  // Cameras at the original 112x84, one per frame; observations in original pixels.
  ASSERT_EQ(e.model.cameras.size(), 3u);
  EXPECT_EQ(e.model.cameras[0].width, 112);
  EXPECT_NEAR(e.model.cameras[0].params[0], 96.0, 1e-3);  // 48 model px focal at scale 0.5
  EXPECT_TRUE(e.warnings.empty());
}

TEST(ColmapExport, DepthThatDisagreesMakesNoObservation) {
  TempDir dir;
  auto sc = synthetic_scene();
  // Frame 1's depth 30 % too far: its points are nowhere near the others'.
  for (size_t i = size_t(42 * 56); i < size_t(2 * 42 * 56); ++i) sc.out.depth[i] *= 1.3f;
  const auto e = export_scene(sc, dir.path());
  EXPECT_TRUE(e.model.images[1].points2d.empty()) << e.model.images[1].points2d.size();
  EXPECT_FALSE(e.model.images[0].points2d.empty());
  EXPECT_LE(check_observations(e.model), pipeline::kColmapMaxReprojectionErrorModelPx);
}

TEST(ColmapExport, SharedCameraIsOneForFramesOfOneSize) {
  TempDir dir;
  const auto sc = synthetic_scene();
  const auto e = export_scene(sc, dir.path(), {io::ColmapFormat::Binary, true});
  EXPECT_TRUE(fs::exists(dir / "colmap" / "cameras.bin"));
  EXPECT_FALSE(fs::exists(dir / "colmap" / "cameras.txt"));
  ASSERT_EQ(e.model.cameras.size(), 1u);
  for (const auto& im : e.model.images) EXPECT_EQ(im.camera_id, 1u);
  EXPECT_EQ(e.report["cameras"], 1);
  EXPECT_GT(e.model.points.size(), 20u);
  EXPECT_LE(check_observations(e.model), pipeline::kColmapMaxReprojectionErrorModelPx);
}

// The frames' focal lengths 15 % apart: the shared camera (their mean) reprojects up to
// ~5 model px off at the image edges, which is bundle adjustment's to absorb; observations
// are checked against each frame's own prediction, so sharing drops none of them.
TEST(ColmapExport, SharedCameraKeepsTheObservationsOfFramesWithOtherFocalLengths) {
  TempDir dir;
  const auto sc = synthetic_scene(3, 0.15);
  const auto own = export_scene(sc, dir / "own");
  const auto shared = export_scene(sc, dir / "shared", {io::ColmapFormat::Text, true});
  ASSERT_EQ(shared.model.cameras.size(), 1u);
  EXPECT_NEAR(shared.model.cameras[0].params[0], 96.0, 1e-3);  // the mean of 81.6, 96, 110.4
  EXPECT_GT(observations(own.model), 60u);
  EXPECT_EQ(observations(shared.model), observations(own.model));
  EXPECT_LE(check_observations(own.model), pipeline::kColmapMaxReprojectionErrorModelPx);
  EXPECT_GT(check_observations(shared.model), pipeline::kColmapMaxReprojectionErrorModelPx);
}

TEST(ColmapExport, NonPositiveFocalLengthIsAWarning) {
  TempDir dir;
  auto sc = synthetic_scene();
  sc.frames[2].intrinsics.fx = -sc.frames[2].intrinsics.fx;
  const auto e = export_scene(sc, dir.path());
  ASSERT_EQ(e.warnings.size(), 1u);
  EXPECT_NE(e.warnings[0].find("frame frame_2.png: the camera head predicted a focal length that is not positive"),
            std::string::npos) << e.warnings[0];
  EXPECT_LT(e.model.cameras[2].params[0], 0);  // written as predicted
}

// The track head's positions (here the exact projections, 0.3 px off, one frame invisible)
// become the observations.
TEST(ColmapExport, TrackHeadTracksAreTheObservationsWhenItRan) {
  TempDir dir;
  auto sc = synthetic_scene();
  const int64_t N = 12;
  sc.out.N = N;
  sc.out.track.assign(size_t(sc.out.S * N * 2), 0);
  sc.out.vis.assign(size_t(sc.out.S * N), 1.0f);
  sc.out.conf.assign(size_t(sc.out.S * N), 1.0f);
  const auto maps = pipeline::world_point_maps(sc.out, sc.frames, pipeline::PointSource::DepthUnprojection);
  for (int64_t n = 0; n < N; ++n) {
    const int64_t qx = 14 + 3 * n, qy = 10 + n % 3 * 10;
    const float* X = maps.point(0, qy, qx);
    for (int64_t s = 0; s < sc.out.S; ++s) {
      const auto& cam = sc.frames[size_t(s)].model_camera;
      const Eigen::Vector3d c = cam.extrinsic.leftCols<3>() * Eigen::Vector3d(X[0], X[1], X[2]) + cam.extrinsic.col(3);
      const Eigen::Vector3d p = cam.intrinsic * c;
      const size_t i = size_t(s * N + n);
      sc.out.track[2 * i] = float(p.x() / p.z() + (s ? 0.3 : 0.0));
      sc.out.track[2 * i + 1] = float(p.y() / p.z());
    }
  }
  sc.out.vis[size_t(2 * N + 5)] = 0.1f;  // query 5 not visible in frame 2
  const auto e = export_scene(sc, dir.path());
  EXPECT_EQ(e.report["observations_from"], "track head");
  ASSERT_GE(e.model.points.size(), 10u);
  EXPECT_LE(check_observations(e.model), 0.31);  // the 0.3 model px the tracks are off
  size_t with_three = 0;
  for (const auto& p : e.model.points) with_three += p.track.size() == 3;
  EXPECT_EQ(with_three + 1, e.model.points.size()) << "query 5 has two views, the rest three";
}

}  // namespace
}  // namespace vge::test
