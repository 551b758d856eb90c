// COLMAP itself on what we export (Debian's `colmap`, installed by tools/dev setup): its
// model_analyzer reads the model and counts observations and multi-view tracks, and its
// bundle_adjuster runs on it to completion; what the adjuster writes (COLMAP's own binary
// model) reads back with our reader. Skipped only where colmap is not installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "cli/reconstruct_test_util.h"
#include "cli/synthetic_scene.h"
#include "io/colmap.h"
#include "pipeline/colmap_export.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

bool colmap_installed() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }

// Runs `colmap <args>` headless (no display: Qt's offscreen platform), output captured.
CliRun run_colmap(const ScratchDir& dir, const std::string& args) {
  const auto log = dir / "colmap.log";
  const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(log), ""};
}

double analyzer_value(const std::string& out, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(key + ": ([0-9.]+)"))) {
    ADD_FAILURE() << "model_analyzer printed no '" << key << "':\n" << out;
    return -1;
  }
  return std::stod(m[1]);
}

// model_analyzer reads every image (with_tracks: and counts observations and tracks longer
// than one); then bundle_adjuster completes and its output reads back with every image.
void check_with_colmap(const ScratchDir& dir, const fs::path& model, size_t images, bool with_tracks) {
  const auto a = run_colmap(dir, "model_analyzer --path '" + model.string() + "'");
  ASSERT_EQ(a.rc, 0) << a.out;
  std::printf("colmap model_analyzer %s:\n%s", model.filename().c_str(), a.out.c_str());  // in the test log
  EXPECT_EQ(analyzer_value(a.out, "Registered images"), double(images)) << a.out;
  if (with_tracks) {
    EXPECT_GT(analyzer_value(a.out, "Observations"), 0) << a.out;
    EXPECT_GT(analyzer_value(a.out, "Mean track length"), 1.0) << a.out;
  }
  const fs::path adjusted = dir / (model.filename().string() + "_ba");
  fs::create_directories(adjusted);
  const auto ba = run_colmap(dir, "bundle_adjuster --input_path '" + model.string() + "' --output_path '" +
                                      adjusted.string() + "'");
  ASSERT_EQ(ba.rc, 0) << ba.out;
  std::smatch cost;
  if (std::regex_search(ba.out, cost, std::regex("Initial cost[^\n]*\n[^\n]*\n?[^\n]*Final cost[^\n]*")))
    std::printf("colmap bundle_adjuster: %s\n", cost.str().c_str());
  const auto back = io::read_colmap_model(adjusted);
  EXPECT_EQ(back.images.size(), images);
  if (with_tracks) {
    EXPECT_GT(back.points.size(), 0u);
  }
}

TEST(ColmapTool, AnalyzerAndBundleAdjusterAcceptTheSyntheticExport) {
  if (!colmap_installed()) GTEST_SKIP() << "colmap is not installed (tools/dev setup installs it)";
  ScratchDir dir;
  auto sc = synthetic_scene();
  // Depth 0.3 % off, differently per pixel: the observations disagree a little, as VGGT's
  // frames do, so the adjuster has residuals to reduce.
  for (size_t i = 0; i < sc.out.depth.size(); ++i) sc.out.depth[i] *= 1.0f + 0.003f * float(std::sin(double(i) * 12.9898));
  const auto maps = pipeline::world_point_maps(sc.out, sc.frames, pipeline::PointSource::DepthUnprojection);
  for (const auto& [name, options] : {std::pair{"text", pipeline::ColmapOptions{io::ColmapFormat::Text, false}},
                                      std::pair{"binary_shared", pipeline::ColmapOptions{io::ColmapFormat::Binary, true}}}) {
    SCOPED_TRACE(name);
    const fs::path out = dir / name;
    pipeline::write_colmap_export(out, sc.out, sc.batch, sc.frames, maps, 1.0, options, {});
    check_with_colmap(dir, out / "colmap", 3, true);
  }
}

// The whole program: reconstruct with the tiny fixture model on real frames, binary and
// text, then COLMAP on the result. The fixture's weights are random: its frames' depth and
// cameras disagree, so no observation survives the reprojection check and the model has
// cameras and images only (the scene above is where observations are counted); COLMAP must
// still read it and adjust it without failing.
TEST(ColmapTool, AnalyzerAndBundleAdjusterAcceptAReconstruction) {
  if (!colmap_installed()) GTEST_SKIP() << "colmap is not installed (tools/dev setup installs it)";
  ScratchDir dir;
  const auto r = run_cli(dir, "reconstruct '" + kDemoData.string() + "' " + tiny_args() +
                                  " --frames 4 --embedding weightfree --colmap-format both --out '" +
                                  (dir / "out").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  check_with_colmap(dir, dir / "out" / "colmap", 4, false);
}

}  // namespace
}  // namespace vge::test
