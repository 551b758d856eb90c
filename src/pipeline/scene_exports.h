#pragma once
// Step 4 of reconstruct: the model's outputs as files other tools open.
//   points.ply          coloured (the model's input pixels), confidence-filtered cloud
//   colmap/             a sparse model with observations (colmap_export.h)
//   trajectory.tum      camera-to-world poses of the chosen frames (evo, TUM tools)
//   tracks.csv          track head (when run): each query's position, visibility and
//                       confidence in every frame, in model and original pixels
// depth/ comes after the ground-truth evaluation, which may give it a metric scale
// (depth_exports.h).
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/ply.h"
#include "io/preprocess.h"
#include "model/vggt.h"
#include "pipeline/frame_geometry.h"
#include "pipeline/colmap_export.h"
#include "pipeline/point_maps.h"

namespace vge::pipeline {

// Confidence filter: `threshold` >= 0 keeps confidence >= threshold; otherwise the
// `percentile` % least confident points are dropped (VGGT's demo: 50).
struct CloudOptions {
  PointSource source = PointSource::DepthUnprojection;
  double percentile = 50;
  double threshold = -1;
};

struct CloudStats {
  size_t candidates = 0;  // finite points of image (not padding) pixels
  size_t kept = 0;
  double threshold = 0;   // the confidence the filter applied
};

io::PointCloud build_point_cloud(const PointMaps& maps, const io::ImageBatch& batch,
                                 const std::vector<FrameGeometry>& frames, const CloudOptions& options,
                                 CloudStats* stats = nullptr);

// Writes everything above into `folder` (which exists). Returns the files written
// (relative to folder) and per-frame details for report.json.
struct ExportSummary {
  std::vector<std::string> files;
  nlohmann::json frames;  // per frame: name, size, intrinsics, transform
  CloudStats cloud;
  size_t colmap_points = 0;
  nlohmann::json colmap;  // report.json's "colmap" (colmap_export.h)
};
ExportSummary write_scene(const std::filesystem::path& folder, const model::VggtOutputs& out,
                          const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                          const CloudOptions& options, const ColmapOptions& colmap, const io::WarningSink& warn);

}  // namespace vge::pipeline
