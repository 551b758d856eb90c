// reconstruct's depth/: files named and tagged "up to scale" (metric only after a Sim(3)
// alignment to ground truth), colour previews at the original resolution with a legend,
// and a sidecar per frame that says units, scale and both resolutions.
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/reconstruct_test_util.h"
#include "io/color_preview.h"
#include "io/depth_export.h"
#include "io/png_text.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

TEST(ReconstructDepth, UpToScaleMapsPreviewsAndSidecars) {
  ScratchDir tmp;
  pipeline::reconstruct(tiny_options(kFrames, tmp / "out"), {}, &context());
  const fs::path out = tmp / "out";
  const auto rep = read_json(out / "report.json");
  ASSERT_EQ(rep["frames"].size(), 3u);
  for (const auto& fj : rep["frames"]) {
    const std::string stem = "depth/" + fs::path(fj["name"].get<std::string>()).stem().string();
    const auto side = read_json(out / (stem + ".json"));
    EXPECT_EQ(side["units"], "up to scale");
    EXPECT_FALSE(side.contains("metric"));
    EXPECT_EQ(side["model_resolution"]["width"], 56);
    EXPECT_EQ(side["original_resolution"]["width"], 160);
    EXPECT_EQ(side["up_to_scale"]["png"], stem + "_depth_up_to_scale.png");
    EXPECT_EQ(io::read_png_text(out / (stem + "_depth_up_to_scale.png")).at("depth_units"), "up to scale");
    EXPECT_EQ(fj["depth"]["sidecar"], stem + ".json");

    // Previews: 160x120 (the original frames) above the legend strip.
    for (const char* kind : {"depth", "confidence"}) {
      SCOPED_TRACE(kind);
      const auto& pj = side["previews"][kind];
      const fs::path file = out / pj["file"].get<std::string>();
      EXPECT_EQ(file.filename().string(), fs::path(stem).filename().string() + "_" + kind + "_preview.png");
      const cv::Mat p = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(p.type(), CV_8UC3);
      EXPECT_EQ(p.cols, 160);
      EXPECT_EQ(p.rows, 120 + io::preview_legend_height(160));
      EXPECT_EQ(pj["legend_height"], io::preview_legend_height(160));
      const auto text = io::read_png_text(file);
      EXPECT_EQ(text.at("units"), std::string(kind) == std::string("depth") ? "up to scale" : "1 + exp(x), >= 1");
      const double lo = std::stod(text.at("range_min")), hi = std::stod(text.at("range_max"));
      EXPECT_LT(lo, hi);
      EXPECT_NEAR(lo, pj["range"][0].get<double>(), 1e-5 * std::abs(lo) + 1e-9);
      // The legend's bar: the colour map's first colour at the left edge, its last at the right.
      const int cmap = std::string(kind) == "depth" ? cv::COLORMAP_TURBO : cv::COLORMAP_VIRIDIS;
      bool bar = false;
      for (int y = 120; y < p.rows && !bar; ++y)
        bar = p.at<cv::Vec3b>(y, 0) == io::colormap_colour(cmap, 0) && p.at<cv::Vec3b>(y, 159) == io::colormap_colour(cmap, 1);
      EXPECT_TRUE(bar);
    }
    // The confidence map itself, at the model resolution, as predicted (>= 1).
    const cv::Mat conf = io::read_depth_pfm(out / side["confidence"]["pfm"].get<std::string>());
    EXPECT_EQ(conf.cols, 56);
    EXPECT_GE(conf.at<float>(20, 20), 1.0f);
  }
}

// With ground truth: depth also in metres, the up-to-scale map times eval.json's Sim(3) scale.
TEST(ReconstructDepth, GroundTruthGivesMetricDepth) {
  ScratchDir tmp;
  pipeline::reconstruct(tiny_options(kDemoData, tmp / "out", 4), {}, &context());
  const fs::path out = tmp / "out";
  const double s = read_json(out / "eval.json")["alignment"]["scale"].get<double>();
  const auto rep = read_json(out / "report.json");
  for (const auto& fj : rep["frames"]) {
    const auto& d = fj["depth"];
    EXPECT_EQ(d["units"], "metres (Sim(3)-aligned to ground truth)");
    EXPECT_DOUBLE_EQ(d["metric"]["metres_per_unit"].get<double>(), s);
    const cv::Mat up = io::read_depth_pfm(out / d["up_to_scale"]["pfm"].get<std::string>());
    const cv::Mat metric = io::read_depth_pfm(out / d["metric"]["pfm"].get<std::string>());
    EXPECT_NEAR(metric.at<float>(10, 10), up.at<float>(10, 10) * s, 1e-5 * std::abs(up.at<float>(10, 10) * s));
    EXPECT_EQ(io::read_png_text(out / d["metric"]["png"].get<std::string>()).at("depth_units"), "metres");
    EXPECT_EQ(io::read_png_text(out / d["previews"]["depth"]["file"].get<std::string>()).at("units"), "metres");
    // The demo frames are 640x480.
    const cv::Mat p = cv::imread((out / d["previews"]["depth"]["file"].get<std::string>()).string());
    EXPECT_EQ(p.cols, 640);
    EXPECT_EQ(p.rows, 480 + io::preview_legend_height(640));
  }
}

}  // namespace
}  // namespace vge::test
