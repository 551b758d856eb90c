#pragma once
// Step 4 of reconstruct: the model's outputs as files other tools open.
//   points.ply          coloured (the model's input pixels), confidence-filtered cloud
//   colmap/             cameras.txt, images.txt, points3D.txt (PINHOLE per frame, original pixels)
//   trajectory.tum      camera-to-world poses of the chosen frames (evo, TUM tools)
//   tracks.csv          track head (when run): each query's position, visibility and
//                       confidence in every frame, in model and original pixels
//   depth/<frame>.png   16-bit, millimetres (0 = none; padding is none)
//   depth/<frame>.pfm   float32 metres (padding is NaN)
// Depth maps are at the model's resolution; report.json gives each frame's transform
// to the original pixels.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/ply.h"
#include "io/preprocess.h"
#include "model/vggt.h"
#include "pipeline/frame_geometry.h"

namespace vge::pipeline {

enum class PointSource {
  DepthUnprojection,  // depth head + camera head (the paper finds this more accurate)
  PointHead,          // the point head's world points
};
PointSource parse_point_source(const std::string& s);  // "depth" | "points"
const char* point_source_name(PointSource s);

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

io::PointCloud build_point_cloud(const model::VggtOutputs& out, const io::ImageBatch& batch,
                                 const std::vector<FrameGeometry>& frames, const CloudOptions& options,
                                 CloudStats* stats = nullptr);

// COLMAP's points3D.txt is text (~80 bytes a point): it gets every n-th point, at most this many.
constexpr size_t kColmapMaxPoints = 100000;

// Writes everything above into `folder` (which exists). Returns the files written
// (relative to folder) and per-frame details for report.json.
struct ExportSummary {
  std::vector<std::string> files;
  nlohmann::json frames;  // per frame: name, size, intrinsics, transform, depth stats
  CloudStats cloud;
  size_t colmap_points = 0;
};
ExportSummary write_scene(const std::filesystem::path& folder, const model::VggtOutputs& out,
                          const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                          const CloudOptions& options);

}  // namespace vge::pipeline
