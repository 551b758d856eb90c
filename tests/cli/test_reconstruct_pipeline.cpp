// reconstruct end to end on the tiny fixture model (random weights: the numbers mean
// nothing, so the tests check the pipeline, that every export parses back with the io
// readers and agrees with report.json, and that two runs give identical files).
#include <cmath>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "cli/reconstruct_test_util.h"
#include "io/colmap.h"
#include "io/depth_export.h"
#include "io/ply.h"
#include "io/trajectory.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

// Every file under `dir` (relative name -> bytes).
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

TEST(ReconstructPipeline, TinyModelWritesEveryExportAndTheyParseBack) {
  ScratchDir tmp;
  const auto r = pipeline::reconstruct(tiny_options(kFrames, tmp / "out"), {}, &context());
  const fs::path out = tmp / "out";
  ASSERT_EQ(r.out, fs::absolute(out));
  const auto rep = read_json(out / "report.json");
  EXPECT_EQ(rep["producer"], "vggt-edge reconstruct");
  EXPECT_EQ(rep["selection"]["k"], 3);
  EXPECT_EQ(rep["selection"]["n"], 4);
  EXPECT_EQ(rep["preprocess"]["width"], 56);
  EXPECT_EQ(rep["preprocess"]["height"], 42);  // 160x120 -> 56 x round(42/14)*14
  for (const char* stage : {"checks", "select", "preprocess", "inference", "export", "total"})
    EXPECT_GT(rep["timings_s"][stage].get<double>(), 0) << stage;
  EXPECT_TRUE(rep["timings_s"]["model"].contains("aggregator"));
  EXPECT_GT(rep["memory"]["peak_device_bytes"].get<uint64_t>(), 0u);
  EXPECT_GT(rep["memory"]["peak_host_rss_bytes"].get<uint64_t>(), 0u);
  // --weights-residency auto: the tiny model and its activations fit, measured by the dry run.
  const auto& res = rep["weights"]["residency"];
  EXPECT_EQ(res["requested"], "auto");
  EXPECT_FALSE(res["streamed"].get<bool>()) << res.dump();
  EXPECT_TRUE(res["measured"].get<bool>()) << res.dump();
  EXPECT_LE(res["needed_bytes"].get<uint64_t>(), res["budget_bytes"].get<uint64_t>());
  EXPECT_FALSE(rep["weights"]["streamed"].get<bool>());
  EXPECT_FALSE(rep.contains("eval"));  // no ground truth beside these frames
  for (const auto& f : rep["files"]) EXPECT_TRUE(fs::exists(out / f.get<std::string>())) << f;

  // PLY: the filtered cloud, coloured, with confidences; half the points by default (median filter).
  const io::PointCloud cloud = io::read_ply(out / "points.ply");
  EXPECT_EQ(cloud.size(), rep["points"]["kept"].get<size_t>());
  EXPECT_EQ(rep["points"]["candidates"].get<size_t>(), 3u * 56 * 42);
  EXPECT_NEAR(double(cloud.size()), 0.5 * 3 * 56 * 42, 3 * 56 * 42 * 0.02);
  ASSERT_EQ(cloud.rgb.size(), cloud.size());
  ASSERT_EQ(cloud.confidence.size(), cloud.size());
  const double thr = rep["points"]["confidence_threshold"];
  for (float c : cloud.confidence) EXPECT_GE(c, thr);

  // COLMAP: one PINHOLE camera per frame in the original 160x120 pixels; poses = the TUM trajectory.
  const io::ColmapModel m = io::read_colmap_model(out / "colmap");
  ASSERT_EQ(m.images.size(), 3u);
  ASSERT_EQ(m.cameras.size(), 3u);
  // Random weights: the frames disagree, so few or no observations pass (tests/cli/test_colmap_export.cpp
  // checks them on a scene of known geometry); the report counts what was written.
  EXPECT_EQ(m.points.size(), rep["colmap"]["points"].get<size_t>());
  EXPECT_EQ(rep["colmap"]["observations_from"], "point maps");
  const io::Trajectory t = io::read_tum_trajectory(out / "trajectory.tum");
  ASSERT_EQ(t.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& cam = m.cameras[i];
    const auto& fj = rep["frames"][i];
    EXPECT_EQ(cam.model, "PINHOLE");
    EXPECT_EQ(cam.width, 160);
    EXPECT_EQ(cam.height, 120);
    EXPECT_NEAR(cam.params[0], fj["intrinsics"]["fx"].get<double>(), 1e-9);
    EXPECT_NEAR(cam.params[2], 80.0, 1e-9);  // the principal point W/2 in model pixels is W/2 in original ones
    EXPECT_NEAR(cam.params[3], 60.0, 1e-9);
    EXPECT_EQ(m.images[i].name, fj["name"].get<std::string>());
    EXPECT_DOUBLE_EQ(t.stamps[i], fj["timestamp"].get<double>());  // TUM list: the frames' own timestamps
    const io::CameraToWorld from_colmap = io::to_camera_to_world(m.images[i].pose);
    EXPECT_LT((from_colmap.centre() - t.poses[i].centre()).norm(), 1e-6);
    EXPECT_LT((from_colmap.rotation() - t.poses[i].rotation()).norm(), 1e-6);
  }

  // Depth: PNG (1000 per unit) and PFM of each frame at the model resolution, the same values.
  for (const auto& fj : rep["frames"]) {
    const auto& up = fj["depth"]["up_to_scale"];
    const cv::Mat pfm = io::read_depth_pfm(out / up["pfm"].get<std::string>());
    const cv::Mat png = io::read_depth_png(out / up["png"].get<std::string>());
    ASSERT_EQ(pfm.cols, 56);
    ASSERT_EQ(pfm.rows, 42);
    ASSERT_EQ(png.size(), pfm.size());
    size_t valid = 0;
    for (int y = 0; y < pfm.rows; ++y)
      for (int x = 0; x < pfm.cols; ++x) {
        const float d = pfm.at<float>(y, x), p = png.at<float>(y, x);
        if (p > 0) {
          ++valid;
          EXPECT_NEAR(p, d, 0.0005 + 1e-6) << x << "," << y;
        }
      }
    EXPECT_EQ(valid, up["png_valid_pixels"].get<size_t>());
  }

  const auto sel = read_json(out / "selection.json");
  EXPECT_EQ(sel["strategy"], "kcenter");
  EXPECT_EQ(sel["frames"].size(), 3u);
}

TEST(ReconstructPipeline, TrackHeadWritesTracksOfAGridInTheFirstFrame) {
  ScratchDir tmp;
  auto o = tiny_options(kFrames, tmp / "out");
  o.heads = model::parse_heads("camera,depth,point,track");
  o.track_points = 12;
  pipeline::reconstruct(o, {}, &context());
  const auto rep = read_json(tmp / "out" / "report.json");
  EXPECT_NE(rep["files"].dump().find("tracks.csv"), std::string::npos);
  std::istringstream csv(slurp(tmp / "out" / "tracks.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "query,frame,name,x_model,y_model,x,y,visibility,confidence");
  int rows = 0;
  std::map<int, int> per_query;
  while (std::getline(csv, line)) {
    ++rows;
    int q = 0;
    long long frame = 0;
    char name[256];
    double xm, ym, x, y, vis, conf;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lld,%255[^,],%lf,%lf,%lf,%lf,%lf,%lf", &q, &frame, name, &xm, &ym, &x, &y,
                          &vis, &conf), 9) << line;
    ++per_query[q];
    EXPECT_TRUE(vis >= 0 && vis <= 1 && conf >= 0 && conf <= 1) << line;
    if (per_query[q] == 1) {  // the first frame: the track head returns the query itself, inside the image
      EXPECT_TRUE(xm > 0 && xm < 56 && ym > 0 && ym < 42) << line;
      EXPECT_NEAR(x, xm * 160.0 / 56.0, 0.6) << "original pixels: 160x120 scaled to 56 wide";
    }
  }
  EXPECT_EQ(rows, 12 * 3);
  EXPECT_EQ(per_query.size(), 12u);
}

TEST(ReconstructPipeline, TwoRunsGiveIdenticalOutputs) {
  ScratchDir tmp;
  pipeline::reconstruct(tiny_options(kFrames, tmp / "a"), {}, &context());
  pipeline::reconstruct(tiny_options(kFrames, tmp / "b"), {}, &context());
  auto a = tree(tmp / "a"), b = tree(tmp / "b");
  // report.json holds timings and its own path: everything else must match byte for byte.
  a.erase("report.json");
  b.erase("report.json");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GE(a.size(), 24u);  // points, 3 colmap, trajectory, 3 x 6 depth, selection
  for (const auto& [name, bytes] : a) EXPECT_TRUE(bytes == b[name]) << name << " differs between two runs";
}

TEST(ReconstructPipeline, GroundTruthGivesAteAndPlot) {
  ScratchDir tmp;
  auto o = tiny_options(kDemoData, tmp / "out", 5);
  const auto r = pipeline::reconstruct(o, {}, &context());
  const auto ev = read_json(tmp / "out" / "eval.json");
  EXPECT_EQ(ev["frames"], 5);
  EXPECT_GE(ev["frames_with_ground_truth"].get<int>(), 3);
  ASSERT_TRUE(ev["ate"].is_object()) << ev.dump();
  EXPECT_TRUE(std::isfinite(ev["ate"]["rmse"].get<double>()));
  EXPECT_EQ(ev["alignment"]["mode"], "sim3");
  EXPECT_TRUE(ev.contains("pose_auc"));
  EXPECT_GT(fs::file_size(tmp / "out" / "trajectory_plot.png"), 1000u);
  const auto gt = io::read_tum_trajectory(tmp / "out" / "groundtruth.tum");
  EXPECT_EQ(gt.size(), ev["frames_with_ground_truth"].get<size_t>());
  EXPECT_DOUBLE_EQ(r.report["eval"]["ate_rmse"].get<double>(), ev["ate"]["rmse"].get<double>());
}

void grey_sixteen_bit_alpha(const fs::path& dir) {
  fs::create_directories(dir);
  write_image(dir / "a_gray.png", test_image(160, 120, CV_8UC1, 1));
  write_image(dir / "b_16bit.png", test_image(160, 120, CV_16UC3, 2));
  write_image(dir / "c_alpha.png", test_image(120, 160, CV_8UC4, 3));  // portrait: taller
}

// Grayscale, 16-bit and RGBA images of different shapes in one folder, crop mode: all
// work; the landscape ones are padded to the portrait one's height, with a warning, and
// no point comes from the padding.
TEST(ReconstructPipeline, GrayscaleSixteenBitAlphaAndMixedShapesWork) {
  ScratchDir tmp;
  grey_sixteen_bit_alpha(tmp / "in");
  std::vector<std::string> warnings;
  pipeline::ReconstructCallbacks cb;
  cb.warn = [&](const std::string& w) { warnings.push_back(w); };
  const auto r = pipeline::reconstruct(tiny_options(tmp / "in", tmp / "out", 3), cb, &context());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "the chosen frames differ in shape (model sizes 56x42 (2), 56x56 (1)): padded (white) to "
                         "56x56 as the official preprocessing does");
  // 120x160 -> 56x70, centre-cropped to 56x56; 160x120 -> 56x42 with 7 white rows above and below.
  EXPECT_EQ(r.report["points"]["candidates"].get<size_t>(), 2u * 56 * 42 + 56u * 56);
  const cv::Mat d = io::read_depth_pfm(tmp / "out" / "depth" / "b_16bit_depth_up_to_scale.pfm");
  EXPECT_TRUE(std::isnan(d.at<float>(55, 28)));
  EXPECT_FALSE(std::isnan(d.at<float>(7, 28)));
}

// Pad mode: every frame becomes 56x56 with its own white border; no warning.
TEST(ReconstructPipeline, PadModeLeavesOutThePadding) {
  ScratchDir tmp;
  grey_sixteen_bit_alpha(tmp / "in");
  std::vector<std::string> warnings;
  pipeline::ReconstructCallbacks cb;
  cb.warn = [&](const std::string& w) { warnings.push_back(w); };
  auto o = tiny_options(tmp / "in", tmp / "out", 3);
  o.mode = io::PreprocessMode::Pad;
  const auto r = pipeline::reconstruct(o, cb, &context());
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  EXPECT_EQ(r.report["preprocess"]["width"], 56);
  EXPECT_EQ(r.report["preprocess"]["height"], 56);
  // Pad: 160x120 -> 56x42 inside 56x56, 120x160 -> 42x56: content pixels only.
  EXPECT_EQ(r.report["points"]["candidates"].get<size_t>(), 2u * 56 * 42 + 42u * 56);
  const auto m = io::read_colmap_model(tmp / "out" / "colmap");
  ASSERT_EQ(m.cameras.size(), 3u);
  EXPECT_EQ(m.cameras[2].width, 120);
  EXPECT_EQ(m.cameras[2].height, 160);
  // The padded PFM marks the padding as no depth.
  const cv::Mat d = io::read_depth_pfm(tmp / "out" / "depth" / "a_gray_depth_up_to_scale.pfm");
  EXPECT_TRUE(std::isnan(d.at<float>(0, 28)));   // the white band above the landscape image
  EXPECT_FALSE(std::isnan(d.at<float>(28, 28)));
}

TEST(ReconstructPipeline, PointHeadAndAbsoluteThresholdAndAllFrames) {
  ScratchDir tmp;
  auto o = tiny_options(kFrames, tmp / "out");
  o.frames.strategy = "all";
  o.cloud.source = pipeline::PointSource::PointHead;
  o.cloud.threshold = 0;  // keep every point (confidences are >= 1)
  const auto r = pipeline::reconstruct(o, {}, &context());
  EXPECT_EQ(r.report["selection"]["k"], 4);
  EXPECT_EQ(r.report["points"]["from"], "points");
  EXPECT_EQ(r.report["points"]["kept"].get<size_t>(), 4u * 56 * 42);
  EXPECT_EQ(io::read_ply(tmp / "out" / "points.ply").size(), 4u * 56 * 42);
}

// More frames asked for than the input has: all of them, with a warning only when the
// user asked (the default K must not warn on a short sequence).
TEST(ReconstructPipeline, MoreFramesThanTheInputUsesAll) {
  ScratchDir tmp;
  std::vector<std::string> warnings;
  pipeline::ReconstructCallbacks cb;
  cb.warn = [&](const std::string& w) { warnings.push_back(w); };
  auto o = tiny_options(kFrames, tmp / "a", 10);
  auto r = pipeline::reconstruct(o, cb, &context());
  EXPECT_EQ(r.report["selection"]["k"], 4);
  // The random weights also give one of these frames an infinite focal length (a warning of its own).
  const auto about_frames = [&] {
    std::vector<std::string> w;
    for (const auto& s : warnings)
      if (s.find("focal length") == std::string::npos) w.push_back(s);
    return w;
  };
  ASSERT_EQ(about_frames().size(), 1u);
  EXPECT_EQ(about_frames()[0], "--frames 10 is more than the 4 frames read: using all 4");
  warnings.clear();
  o.out = tmp / "b";
  o.frames.frames_given = false;
  r = pipeline::reconstruct(o, cb, &context());
  EXPECT_EQ(r.report["selection"]["k"], 4);
  EXPECT_TRUE(about_frames().empty());
}

// A video: the chosen frames are saved losslessly in DIR/images/, named by frame number,
// and the COLMAP model refers to them by those names.
TEST(ReconstructPipeline, VideoFramesAreSavedAndExported) {
  ScratchDir tmp;
  const fs::path video = tmp / "walk.avi";
  {
    cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {160, 120});
    ASSERT_TRUE(w.isOpened()) << "OpenCV cannot write MJPG .avi here";
    for (int i = 0; i < 12; ++i) w.write(test_image(160, 120, CV_8UC3, uint32_t(i * 5)));
  }
  auto o = tiny_options(video, tmp / "out", 3);
  o.frames.strategy = "uniform";
  const auto r = pipeline::reconstruct(o, {}, &context());
  EXPECT_EQ(r.report["selection"]["source"], "video");
  const auto m = io::read_colmap_model(tmp / "out" / "colmap");
  ASSERT_EQ(m.images.size(), 3u);
  EXPECT_EQ(m.images[0].name, "frame_000000.png");
  EXPECT_EQ(m.images[2].name, "frame_000011.png");  // uniform: first and last
  for (const auto& im : m.images) {
    const cv::Mat saved = cv::imread((tmp / "out" / "images" / im.name).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(saved.cols, 160) << im.name;
  }
  // Stamped with the container's frame times (10 fps): frames 0, 5, 11 at 0, 0.5, 1.1 s.
  const auto traj = io::read_tum_trajectory(tmp / "out" / "trajectory.tum");
  ASSERT_EQ(traj.size(), 3u);
  const std::vector<double> want{0.0, 0.5, 1.1};
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(traj.stamps[i], want[i], 1e-3) << i;

  // --fps 5: every other frame (0, 2, ..., 10) before selecting; uniform 3 of the 6.
  auto by_time = tiny_options(video, tmp / "out5", 3);
  by_time.frames.strategy = "uniform";
  by_time.frames.fps = 5;
  pipeline::reconstruct(by_time, {}, &context());
  const auto t5 = io::read_tum_trajectory(tmp / "out5" / "trajectory.tum");
  ASSERT_EQ(t5.size(), 3u);
  const std::vector<double> want5{0.0, 0.4, 1.0};
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(t5.stamps[i], want5[i], 1e-3) << i;
}

TEST(ReconstructPipeline, HugeImageIsDownscaled) {
  ScratchDir tmp;
  fs::create_directories(tmp / "in");
  write_image(tmp / "in" / "huge.jpg", test_image(6000, 4500, CV_8UC3, 4));  // 27 MP
  write_image(tmp / "in" / "small.jpg", test_image(160, 120, CV_8UC3, 5));
  const auto r = pipeline::reconstruct(tiny_options(tmp / "in", tmp / "out", 2), {}, &context());
  const auto m = io::read_colmap_model(tmp / "out" / "colmap");
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[0].width, 6000);
  EXPECT_NEAR(m.cameras[0].params[2], 3000, 1e-6);
}

}  // namespace
}  // namespace vge::test
