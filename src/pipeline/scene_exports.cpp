#include "pipeline/scene_exports.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "io/atomic_file.h"
#include "io/colmap.h"
#include "io/depth_export.h"
#include "io/trajectory.h"
#include "vggt_edge/error.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

std::string stem_of(const std::string& name) { return fs::path(name).stem().string(); }

// Frame s of depth [S, H, W, 1] as metres, NaN outside the image content.
cv::Mat depth_map(const model::VggtOutputs& out, int64_t s, const PixelRect& rect) {
  cv::Mat m(int(out.H), int(out.W), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const float* d = out.depth.data() + s * out.H * out.W;
  for (int64_t y = rect.y0; y < rect.y1; ++y)
    for (int64_t x = rect.x0; x < rect.x1; ++x) m.at<float>(int(y), int(x)) = d[y * out.W + x];
  return m;
}

io::PointCloud every_nth(const io::PointCloud& c, size_t max_points) {
  if (c.size() <= max_points) return c;
  const size_t step = (c.size() + max_points - 1) / max_points;
  io::PointCloud out;
  for (size_t i = 0; i < c.size(); i += step) {
    out.xyz.push_back(c.xyz[i]);
    out.rgb.push_back(c.rgb[i]);
  }
  return out;
}

// tracks.csv: one row per (query, frame), positions in the model's pixels and in the frame's
// original pixels (io::ImageTransform::to_original, the transform every export shares).
std::string tracks_csv(const model::VggtOutputs& out, const std::vector<FrameGeometry>& frames) {
  std::string csv = "query,frame,name,x_model,y_model,x,y,visibility,confidence\n";
  char line[512];
  for (int64_t n = 0; n < out.N; ++n)
    for (int64_t s = 0; s < out.S; ++s) {
      const int64_t i = s * out.N + n;
      const double xm = out.track[size_t(2 * i)], ym = out.track[size_t(2 * i + 1)];
      const io::PixelXY o = frames[size_t(s)].transform.to_original(xm, ym);
      std::snprintf(line, sizeof line, "%lld,%lld,%s,%.3f,%.3f,%.3f,%.3f,%.5f,%.5f\n", (long long)n,
                    (long long)frames[size_t(s)].index, frames[size_t(s)].export_name.c_str(), xm, ym,
                    o.x, o.y, double(out.vis[size_t(i)]),
                    double(out.conf[size_t(i)]));
      csv += line;
    }
  return csv;
}

}  // namespace

ExportSummary write_scene(const fs::path& folder, const model::VggtOutputs& out, const io::ImageBatch& batch,
                          const std::vector<FrameGeometry>& frames, const CloudOptions& options) {
  ExportSummary sum;
  const io::PointCloud cloud = build_point_cloud(out, batch, frames, options, &sum.cloud);
  io::write_ply(folder / "points.ply", cloud, false);
  sum.files.push_back("points.ply");

  std::vector<io::ColmapExportFrame> cf;
  io::Trajectory traj;
  for (const auto& f : frames) {
    cf.push_back({f.export_name, f.transform.original_width, f.transform.original_height, f.intrinsics, f.pose});
    traj.push_back(f.timestamp ? *f.timestamp : double(f.index), f.pose);
  }
  const io::PointCloud colmap_cloud = every_nth(cloud, kColmapMaxPoints);
  sum.colmap_points = colmap_cloud.size();
  io::write_colmap_model(folder / "colmap", io::make_colmap_model(cf, colmap_cloud), false);
  for (const char* f : {"colmap/cameras.txt", "colmap/images.txt", "colmap/points3D.txt"}) sum.files.push_back(f);
  io::write_tum_trajectory(folder / "trajectory.tum", traj, false);
  sum.files.push_back("trajectory.tum");
  if (out.N > 0 && out.track.size() == size_t(out.S * out.N * 2)) {
    io::write_file_atomic(folder / "tracks.csv", tracks_csv(out, frames), false);
    sum.files.push_back("tracks.csv");
  }

  sum.frames = nlohmann::json::array();
  const bool has_depth = out.depth.size() == size_t(out.S * out.H * out.W);
  if (has_depth) {
    std::error_code ec;
    fs::create_directories(folder / "depth", ec);
    if (ec) throw io::IoError((folder / "depth").string() + ": cannot create folder: " + ec.message());
  }
  for (size_t s = 0; s < frames.size(); ++s) {
    const auto& f = frames[s];
    const auto& t = f.transform;
    nlohmann::json j{{"index", f.index},
                     {"name", f.export_name},
                     {"width", t.original_width},
                     {"height", t.original_height},
                     {"intrinsics", {{"fx", f.intrinsics.fx}, {"fy", f.intrinsics.fy}, {"cx", f.intrinsics.cx}, {"cy", f.intrinsics.cy}}},
                     {"to_model_pixels", {{"scale_x", t.scale_x}, {"scale_y", t.scale_y}, {"offset_x", t.offset_x}, {"offset_y", t.offset_y}}}};
    if (f.timestamp) j["timestamp"] = *f.timestamp;
    if (has_depth) {
      const cv::Mat d = depth_map(out, int64_t(s), content_rect(t, out.H, out.W));
      const std::string stem = "depth/" + stem_of(f.export_name);
      const auto rep = io::write_depth_png_mm(folder / (stem + ".png"), d, false);
      io::write_depth_pfm(folder / (stem + ".pfm"), d, false);
      sum.files.push_back(stem + ".png");
      sum.files.push_back(stem + ".pfm");
      j["depth"] = {{"png", stem + ".png"}, {"pfm", stem + ".pfm"}, {"width", out.W}, {"height", out.H},
                    {"png_valid_pixels", rep.valid}, {"png_out_of_range_pixels", rep.out_of_range}};
    }
    sum.frames.push_back(j);
  }
  return sum;
}

}  // namespace vge::pipeline
