#pragma once
// Shared by the view tests: a synthetic reconstruction folder (a sphere on a floor seen by an
// arc of cameras, with frame images and ground truth that a known Sim(3) maps onto them), the
// scene JSON read back out of a page, and the programs the tests run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "io/colmap.h"
#include "io/ply.h"
#include "io/trajectory.h"

namespace vge::test {

namespace view_fs = std::filesystem;

struct SyntheticOptions {
  size_t points = 20000;
  int cameras = 5;
  bool ground_truth = true;
};

// The Sim(3) of the synthetic eval.json: ground truth = s R x + t.
inline double kGtScale = 2.0;
inline Eigen::Matrix3d gt_rotation() { return Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix(); }
inline Eigen::Vector3d gt_translation() { return {1, -2, 3}; }

// A camera at `centre` looking at `target`, OpenCV axes with world +y down.
inline io::CameraToWorld look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized(), x = Eigen::Vector3d(0, 1, 0).cross(z).normalized(), y = z.cross(x);
  io::CameraToWorld p;
  p.T.linear() << x, y, z;
  p.T.translation() = centre;
  return p;
}

// Writes DIR as `reconstruct` lays it out (points.ply, colmap/, trajectory.tum, selection.json,
// frame images elsewhere, eval.json + groundtruth.tum).
inline void write_synthetic_reconstruction(const view_fs::path& dir, const SyntheticOptions& o = {}) {
  view_fs::create_directories(dir);
  io::PointCloud cloud;
  const Eigen::Vector3f sphere(0, 0, 4);
  for (size_t i = 0; i < o.points; ++i) {
    // Half on a unit sphere (coloured by its normal), half on a checkered floor below it (y = 1).
    const double u = (double(i) + 0.5) / double(o.points);
    Eigen::Vector3f p;
    std::array<uint8_t, 3> rgb;
    if (i % 2 == 0) {
      const double zc = 1 - 2 * u, r = std::sqrt(std::max(0.0, 1 - zc * zc)), phi = double(i) * 2.39996323;
      const Eigen::Vector3f n(float(r * std::cos(phi)), float(r * std::sin(phi)), float(zc));
      p = sphere + n;
      rgb = {uint8_t(127 + 127 * n.x()), uint8_t(127 + 127 * n.y()), uint8_t(127 + 127 * n.z())};
    } else {
      const float x = float(std::fmod(double(i) * 0.6180339887, 1.0) * 6 - 3), z = float(u * 6 + 1);
      p = {x, 1.0f, z};
      const bool dark = (int(std::floor(x)) + int(std::floor(z))) % 2 == 0;
      rgb = dark ? std::array<uint8_t, 3>{60, 60, 70} : std::array<uint8_t, 3>{200, 200, 190};
    }
    cloud.xyz.push_back(p);
    cloud.rgb.push_back(rgb);
    cloud.confidence.push_back(float(1 + 4 * u));
  }
  io::write_ply(dir / "points.ply", cloud, true);

  const view_fs::path frames = dir.parent_path() / (dir.filename().string() + "-frames");
  view_fs::create_directories(frames);
  std::vector<io::ColmapExportFrame> cams;
  io::Trajectory est, gt;
  nlohmann::json selected = nlohmann::json::array();
  for (int k = 0; k < o.cameras; ++k) {
    const double a = (o.cameras > 1 ? double(k) / (o.cameras - 1) - 0.5 : 0) * 1.2;
    const io::CameraToWorld pose = look_at({4 * std::sin(a), -1.0, 4 - 4 * std::cos(a)}, {0, 0, 4});
    const std::string name = "frame" + std::to_string(k) + ".png";
    cams.push_back({name, 320, 240, {260, 260, 160, 120}, pose});
    est.push_back(100.0 + k, pose);
    io::CameraToWorld g;
    g.T.linear() = gt_rotation() * pose.T.linear();
    g.T.translation() = kGtScale * (gt_rotation() * pose.T.translation()) + gt_translation();
    gt.push_back(100.0 + k, g);
    cv::Mat image(240, 320, CV_8UC3, cv::Scalar(40 + 40 * k, 120, 200 - 30 * k));
    cv::putText(image, std::to_string(k), {120, 170}, cv::FONT_HERSHEY_SIMPLEX, 4, cv::Scalar(255, 255, 255), 8);
    cv::imwrite((frames / name).string(), image);
    selected.push_back({{"index", k}, {"name", (frames / name).string()}, {"export_name", name}, {"timestamp", 100.0 + k}});
  }
  io::write_colmap_model(dir / "colmap", io::make_colmap_model(cams), true);
  io::write_tum_trajectory(dir / "trajectory.tum", est, true);
  std::ofstream(dir / "selection.json") << nlohmann::json{{"frames", selected}}.dump(2);
  if (o.ground_truth) {
    io::write_tum_trajectory(dir / "groundtruth.tum", gt, true);
    const Eigen::Matrix3d R = gt_rotation();
    const Eigen::Vector3d t = gt_translation();
    const nlohmann::json eval{
        {"alignment", {{"mode", "sim3"}, {"scale", kGtScale},
                       {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                       {"translation", {t.x(), t.y(), t.z()}}}},
        {"ate", {{"rmse", 0.0}}}};
    std::ofstream(dir / "eval.json") << eval.dump(2);
  }
}

inline std::string read_text(const view_fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The page's <script id="scene-data"> as JSON.
inline nlohmann::json scene_data_of(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"scene-data\">";
  const size_t a = html.find(open);
  if (a == std::string::npos) return {};
  const size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// The value of `attribute` in the first tag that `tag_marker` is part of ("id=\"point-count\"",
// "<html"); "" when absent. Attributes may come in any order (a browser's DOM dump).
inline std::string attribute_of(const std::string& html, const std::string& tag_marker, const std::string& attribute) {
  const size_t at = html.find(tag_marker);
  if (at == std::string::npos) return "";
  const size_t tag_start = html.rfind('<', at), tag_end = html.find('>', at);
  const std::string tag = html.substr(tag_start, tag_end - tag_start);
  const std::string key = " " + attribute + "=\"";
  const size_t k = tag.find(key);
  if (k == std::string::npos) return "";
  return tag.substr(k + key.size(), tag.find('"', k + key.size()) - k - key.size());
}

}  // namespace vge::test
