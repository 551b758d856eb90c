#include "pipeline/scene_exports.h"

#include <cmath>
#include <cstdio>

#include "io/atomic_file.h"
#include "io/trajectory.h"
#include "vggt_edge/error.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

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
                          const std::vector<FrameGeometry>& frames, const CloudOptions& options,
                          const ColmapOptions& colmap, const io::WarningSink& warn) {
  ExportSummary sum;
  const PointMaps maps = world_point_maps(out, frames, options.source);
  const io::PointCloud cloud = build_point_cloud(maps, batch, frames, options, &sum.cloud);
  io::write_ply(folder / "points.ply", cloud, false);
  sum.files.push_back("points.ply");

  const auto cm = write_colmap_export(folder, out, batch, frames, maps, sum.cloud.threshold, colmap, warn);
  sum.files.insert(sum.files.end(), cm.files.begin(), cm.files.end());
  sum.colmap_points = cm.points;
  sum.colmap = cm.report;

  io::Trajectory traj;
  for (const auto& f : frames) traj.push_back(f.timestamp ? *f.timestamp : double(f.index), f.pose);
  io::write_tum_trajectory(folder / "trajectory.tum", traj, false);
  sum.files.push_back("trajectory.tum");
  if (out.N > 0 && out.track.size() == size_t(out.S * out.N * 2)) {
    io::write_file_atomic(folder / "tracks.csv", tracks_csv(out, frames), false);
    sum.files.push_back("tracks.csv");
  }

  sum.frames = nlohmann::json::array();
  for (const auto& f : frames) {
    const auto& t = f.transform;
    nlohmann::json j{{"index", f.index},
                     {"name", f.export_name},
                     {"width", t.original_width},
                     {"height", t.original_height},
                     {"intrinsics", {{"fx", f.intrinsics.fx}, {"fy", f.intrinsics.fy}, {"cx", f.intrinsics.cx}, {"cy", f.intrinsics.cy}}},
                     {"to_model_pixels", {{"scale_x", t.scale_x}, {"scale_y", t.scale_y}, {"offset_x", t.offset_x}, {"offset_y", t.offset_y}}}};
    if (f.timestamp) j["timestamp"] = *f.timestamp;
    sum.frames.push_back(j);
  }
  return sum;
}

}  // namespace vge::pipeline
