#include "pipeline/colmap_export.h"

#include <cmath>
#include <map>
#include <optional>

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

// Pinhole projection in a frame's original pixels, nullopt behind the camera.
std::optional<Eigen::Vector2d> project(const io::PinholeIntrinsics& k, const io::WorldToCamera& pose,
                                       const Eigen::Vector3d& X) {
  const Eigen::Vector3d c = pose.T * X;
  if (!(c.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
}

void warn_on_bad_focal_lengths(const std::vector<FrameGeometry>& frames, const io::WarningSink& warn) {
  for (const auto& f : frames) {
    const auto& k = f.intrinsics;
    if (std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0) continue;
    if (warn)
      warn("frame " + f.export_name + ": the camera head predicted a focal length that is not positive (fx " +
           std::to_string(k.fx) + ", fy " + std::to_string(k.fy) +
           " px); written to colmap/ as predicted, but COLMAP's bundle adjuster cannot refine such a camera");
  }
}

}  // namespace

double max_reprojection_error_px(const FrameGeometry& frame, double max_error_model_px) {
  return max_error_model_px / (0.5 * (frame.transform.scale_x + frame.transform.scale_y));
}

size_t add_tracks_to_model(io::ColmapModel& model, const std::vector<SceneTrack>& tracks,
                           const std::vector<FrameGeometry>& frames, double max_error_model_px) {
  std::map<uint32_t, io::PinholeIntrinsics> written;  // camera id -> its PINHOLE fx fy cx cy
  for (const auto& c : model.cameras) written[c.id] = {c.params[0], c.params[1], c.params[2], c.params[3]};
  size_t dropped = 0;
  uint64_t next_id = model.points.empty() ? 1 : model.points.back().id + 1;
  for (const auto& t : tracks) {
    struct Kept {
      size_t image;
      Eigen::Vector2d xy;
      double error;  // with the camera written (COLMAP's ERROR)
    };
    std::vector<Kept> kept;
    for (const auto& v : t.views) {
      const auto& im = model.images[size_t(v.frame)];
      const io::PixelXY o = frames[size_t(v.frame)].transform.to_original(v.x, v.y);
      const Eigen::Vector2d xy(o.x, o.y);
      // The frame's own predicted intrinsics, also under a shared camera: the check is for
      // VGGT's frames agreeing; the shared camera's spread from them is bundle adjustment's.
      const auto reprojected = project(frames[size_t(v.frame)].intrinsics, im.pose, t.xyz);
      const double error = reprojected ? (*reprojected - xy).norm() : INFINITY;
      if (error <= max_reprojection_error_px(frames[size_t(v.frame)], max_error_model_px))
        kept.push_back({size_t(v.frame), xy, (*project(written.at(im.camera_id), im.pose, t.xyz) - xy).norm()});
      else ++dropped;
    }
    if (kept.size() < 2) {
      dropped += kept.size();
      continue;
    }
    io::ColmapPoint3D p;
    p.id = next_id++;
    p.xyz = t.xyz;
    p.rgb = t.rgb;
    for (const auto& k : kept) {
      auto& im = model.images[k.image];
      p.track.emplace_back(im.id, uint32_t(im.points2d.size()));
      im.points2d.push_back({k.xy.x(), k.xy.y(), int64_t(p.id)});
      p.error += k.error / double(kept.size());
    }
    model.points.push_back(std::move(p));
  }
  return dropped;
}

ColmapExportSummary write_colmap_export(const fs::path& folder, const model::VggtOutputs& out,
                                        const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                                        const PointMaps& maps, double min_confidence, const ColmapOptions& options,
                                        const io::WarningSink& warn) {
  warn_on_bad_focal_lengths(frames, warn);
  std::vector<io::ColmapExportFrame> cf;
  for (const auto& f : frames)
    cf.push_back({f.export_name, f.transform.original_width, f.transform.original_height, f.intrinsics, f.pose});
  io::ColmapModel model = io::make_colmap_model(cf, {}, options.shared_camera);

  const bool from_track_head = out.N > 0 && !out.track.empty();
  PointMapMatching matching;
  matching.min_confidence = min_confidence;
  const std::vector<SceneTrack> tracks = from_track_head ? tracks_from_track_head(out, maps, batch, frames)
                                                         : tracks_from_point_maps(maps, batch, frames, matching);
  const size_t dropped = add_tracks_to_model(model, tracks, frames);
  io::write_colmap_model(folder / "colmap", model, false, options.format);

  ColmapExportSummary sum;
  for (const auto& name : io::colmap_file_names(options.format)) sum.files.push_back("colmap/" + name);
  size_t observations = 0;
  double error_sum = 0;
  for (const auto& p : model.points) {
    observations += p.track.size();
    error_sum += p.error * double(p.track.size());
  }
  sum.points = model.points.size();
  sum.report = {{"format", options.format == io::ColmapFormat::Text     ? "text"
                           : options.format == io::ColmapFormat::Binary ? "binary"
                                                                        : "both"},
                {"cameras", model.cameras.size()},
                {"shared_camera", options.shared_camera},
                {"observations_from", from_track_head ? "track head" : "point maps"},
                {"points", model.points.size()},
                {"observations", observations},
                {"mean_track_length", model.points.empty() ? 0.0 : double(observations) / double(model.points.size())},
                {"mean_reprojection_error_px", observations ? error_sum / double(observations) : 0.0},
                {"max_reprojection_error_model_px", kColmapMaxReprojectionErrorModelPx},
                {"candidate_tracks", tracks.size()},
                {"dropped_observations", dropped}};
  if (!from_track_head)
    sum.report["point_map_matching"] = {{"min_confidence", min_confidence},
                                        {"cell_px", matching.cell},
                                        {"search_radius_px", matching.search_radius},
                                        {"max_gap_of_depth", matching.max_gap}};
  else
    sum.report["min_visibility"] = kTrackMinVisibility;
  return sum;
}

}  // namespace vge::pipeline
