// The pieces of `reconstruct` that need no model: the staged output folder, where the
// weights come from, and the camera mapping back to the original pixels.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "io/atomic_file.h"
#include "io/test_safetensors_util.h"
#include "pipeline/frame_geometry.h"
#include "io/staged_output_dir.h"
#include "pipeline/weights_locator.h"
#include "support/scoped_env.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;
using io::StagedOutputDir;

size_t entries(const fs::path& dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(StagedOutputDir, AppearsOnlyOnCommit) {
  ScratchDir tmp;
  const fs::path out = tmp / "out";
  {
    StagedOutputDir d(out, false, "report.json");
    EXPECT_TRUE(fs::is_directory(d.staging()));
    EXPECT_NE(d.staging().filename().string().find("out.partial-"), std::string::npos);
    write_bytes(d.staging() / "report.json", "{}");
    EXPECT_FALSE(fs::exists(out));
    d.commit();
    EXPECT_FALSE(fs::exists(d.staging()));
  }
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_EQ(entries(tmp / ""), 1u);  // no staging or old folder left next to it
}

TEST(StagedOutputDir, NotCommittedLeavesNothing) {
  ScratchDir tmp;
  {
    StagedOutputDir d(tmp / "out", false, "report.json");
    write_bytes(d.staging() / "points.ply", "half a file");
  }
  EXPECT_EQ(entries(tmp / ""), 0u);
}

TEST(StagedOutputDir, RefusesAnExistingFolderWithoutOverwrite) {
  ScratchDir tmp;
  fs::create_directories(tmp / "out");
  expect_error<Error>([&] { StagedOutputDir d(tmp / "out", false, "report.json"); }, {"out", "already exists", "--overwrite"});
  EXPECT_EQ(entries(tmp / ""), 1u);
}

TEST(StagedOutputDir, OverwriteReplacesAnEarlierOutput) {
  ScratchDir tmp;
  fs::create_directories(tmp / "out");
  write_bytes(tmp / "out" / "report.json", "old");
  write_bytes(tmp / "out" / "stale.ply", "old");
  StagedOutputDir d(tmp / "out", true, "report.json");
  write_bytes(d.staging() / "report.json", "new");
  d.commit();
  EXPECT_FALSE(fs::exists(tmp / "out" / "stale.ply"));
  std::ifstream in(tmp / "out" / "report.json");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "new");
  EXPECT_EQ(entries(tmp / ""), 1u);
}

TEST(StagedOutputDir, OverwriteNeverWipesAFolderThatIsNotAnOutput) {
  ScratchDir tmp;
  fs::create_directories(tmp / "home");
  write_bytes(tmp / "home" / "thesis.tex", "precious");
  expect_error<Error>([&] { StagedOutputDir d(tmp / "home", true, "report.json"); },
                      {"refusing to replace", "does not look like a vggt-edge output", "report.json"});
  EXPECT_TRUE(fs::exists(tmp / "home" / "thesis.tex"));
}

TEST(StagedOutputDir, UnwritablePlaceFailsBeforeAnyWork) {
  ScratchDir tmp;
  write_bytes(tmp / "file", "x");  // a file where the parent folder should be (read-only dirs do not stop root)
  expect_error<io::IoError>([&] { StagedOutputDir d(tmp / "file" / "out", false, "report.json"); },
                            {"file/out", "cannot create"});
  expect_error<Error>([&] { StagedOutputDir d("/proc/vge-no-such-place/out", false, "report.json"); }, {"cannot create"});
}

TEST(WeightsLocator, FlagThenEnvironmentThenCache) {
  ScratchDir tmp;
  write_bytes(tmp / "flag.safetensors", "x");
  write_bytes(tmp / "env.safetensors", "x");
  fs::create_directories(tmp / "cache" / "vggt-edge");
  write_bytes(tmp / "cache" / "vggt-edge" / "model.safetensors", "x");
  ScopedEnv xdg("XDG_CACHE_HOME", (tmp / "cache").c_str());
  ScopedEnv env("VGGT_EDGE_WEIGHTS", (tmp / "env.safetensors").c_str());
  EXPECT_EQ(pipeline::find_weights((tmp / "flag.safetensors").string())->source, "--weights");
  EXPECT_EQ(pipeline::find_weights("")->source, "VGGT_EDGE_WEIGHTS");
  ScopedEnv no_env("VGGT_EDGE_WEIGHTS", nullptr);
  const auto cached = pipeline::find_weights("");
  ASSERT_TRUE(cached);
  EXPECT_EQ(cached->source, "cache");
  EXPECT_EQ(cached->path, tmp / "cache" / "vggt-edge" / "model.safetensors");
}

TEST(WeightsLocator, ANamedPathThatIsMissingIsAnErrorNotAFallThrough) {
  ScratchDir tmp;
  expect_error<Error>([&] { pipeline::find_weights((tmp / "nope.safetensors").string()); }, {"--weights", "nope.safetensors", "no such file"});
  ScopedEnv env("VGGT_EDGE_WEIGHTS", (tmp / "gone.safetensors").c_str());
  expect_error<Error>([&] { pipeline::find_weights(""); }, {"VGGT_EDGE_WEIGHTS", "gone.safetensors", "no such file"});
}

TEST(WeightsLocator, NoWeightsSaysHowToGetAndQuantizeThem) {
  ScratchDir tmp;
  ScopedEnv env("VGGT_EDGE_WEIGHTS", nullptr);
  ScopedEnv xdg("XDG_CACHE_HOME", (tmp / "empty-cache").c_str());
  EXPECT_FALSE(pipeline::find_weights(""));
  expect_error<Error>([&] { pipeline::require_weights(""); },
                      {"facebook/VGGT-1B", "model.safetensors", "CC BY-NC 4.0", "model card", "VGGT_EDGE_WEIGHTS",
                       (tmp / "empty-cache" / "vggt-edge" / "model.safetensors").string(), "vggt-edge quantize"});
}

TEST(WeightsLocator, RelativeXdgCacheHomeIsIgnored) {
  ScopedEnv xdg("XDG_CACHE_HOME", "relative/cache");
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(pipeline::default_weights_path(), fs::path("/home/someone/.cache/vggt-edge/model.safetensors"));
}

// A camera whose principal point and focal length are known in model pixels maps back
// so that projecting with the original intrinsics lands on the original pixel.
TEST(FrameGeometry, IntrinsicsMapBackThroughCropAndPad) {
  Eigen::Matrix3d K;
  K << 400, 0, 259, 0, 410, 196, 0, 0, 1;  // model 518 x 392 (crop of a 640 x 480 image)
  io::ImageTransform crop{640, 480, 518, 392, 518.0 / 640, 392.0 / 480, 0, 0};
  auto k = pipeline::intrinsics_in_original_pixels(K, crop);
  EXPECT_NEAR(k.fx, 400 * 640 / 518.0, 1e-9);
  EXPECT_NEAR(k.fy, 410 * 480 / 392.0, 1e-9);
  EXPECT_NEAR(k.cx, 320, 1e-9);
  EXPECT_NEAR(k.cy, 240, 1e-9);
  // Pad: 640 x 480 -> 518 x 392 centred in 518 x 518 (63 rows of white above).
  io::ImageTransform pad{640, 480, 518, 392, 518.0 / 640, 392.0 / 480, 0, 63};
  K(1, 2) = 259;
  k = pipeline::intrinsics_in_original_pixels(K, pad);
  EXPECT_NEAR(k.cy, (259 - 63) * 480 / 392.0, 1e-9);
  // A camera-frame point: original projection mapped forward = model projection.
  const Eigen::Vector3d X(0.3, -0.2, 2.0);
  const double u_model = K(0, 0) * X.x() / X.z() + K(0, 2), v_model = K(1, 1) * X.y() / X.z() + K(1, 2);
  const double u_orig = k.fx * X.x() / X.z() + k.cx, v_orig = k.fy * X.y() / X.z() + k.cy;
  EXPECT_NEAR(pad.to_model(u_orig, v_orig).x, u_model, 1e-9);
  EXPECT_NEAR(pad.to_model(u_orig, v_orig).y, v_model, 1e-9);
}

TEST(FrameGeometry, ContentRectLeavesOutThePadding) {
  const io::ImageTransform pad{640, 480, 518, 392, 518.0 / 640, 392.0 / 480, 0, 63};
  const auto r = pipeline::content_rect(pad, 518, 518);
  EXPECT_EQ(r.x0, 0);
  EXPECT_EQ(r.x1, 518);
  EXPECT_EQ(r.y0, 63);
  EXPECT_EQ(r.y1, 63 + 392);
  // Crop mode cut 84 rows off the top (a portrait image): everything in the model image is content.
  const io::ImageTransform crop{480, 640, 518, 686, 518.0 / 480, 686.0 / 640, 0, -84};
  const auto c = pipeline::content_rect(crop, 518, 518);
  EXPECT_EQ(c.y0, 0);
  EXPECT_EQ(c.y1, 518);
}

}  // namespace
}  // namespace vge::test
