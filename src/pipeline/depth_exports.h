#pragma once
// reconstruct's depth/: per frame, <stem> the frame's file name without extension,
//   <stem>_depth_up_to_scale.pfm   float32, VGGT's depth at the model resolution (NaN where
//                                  the model saw no image: padding); its unit is the scene's
//                                  own (VGGT's scene is normalised, not metric)
//   <stem>_depth_up_to_scale.png   the same, 16-bit, 1000 values per unit (PNG chunks
//                                  depth_scale = 1000, depth_units = "up to scale")
//   <stem>_confidence.pfm          float32 depth confidence (1 + exp(x): >= 1, higher = surer)
//   <stem>_depth_preview.png       depth colour-mapped (turbo) at the original resolution
//                                  (longest side at most kPreviewMaxSide: bigger frames are
//                                  scaled down, the scale recorded), with a legend of the
//                                  range and units
//   <stem>_confidence_preview.png  confidence, viridis, likewise
//   <stem>.json                    the frame's metadata: units, scale, both resolutions and
//                                  the pixel mapping between them, the ranges, the files
// When the run has ground truth and a Sim(3) alignment (eval.json), depth scales by the
// alignment's s into metres (rotation and translation leave depth alone):
//   <stem>_depth_metric.pfm        float32 metres
//   <stem>_depth_metric_mm.png     16-bit millimetres (depth_units = "metres")
// and the depth preview is in metres.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/vggt.h"
#include "pipeline/frame_geometry.h"

namespace vge::pipeline {

struct DepthExportSummary {
  std::vector<std::string> files;  // relative to the output folder
  nlohmann::json frames;           // per frame, report.json's frames[i].depth (the sidecar's content)
};

// Needs the depth head (out.depth, out.depth_conf); without it writes nothing.
// metres_per_unit: the Sim(3) scale to ground truth, when there is one.
DepthExportSummary write_depth_exports(const std::filesystem::path& folder, const model::VggtOutputs& out,
                                       const std::vector<FrameGeometry>& frames,
                                       std::optional<double> metres_per_unit);

// Previews of larger frames are scaled down to this longest side (a 27 MP preview of a
// 518-px depth map shows nothing more and takes seconds to encode).
constexpr int kPreviewMaxSide = 2048;

// A model-resolution map at the frame's original resolution times `scale` (nearest model
// pixel through the preprocessing transform; NaN where the model did not see the image,
// e.g. what crop cut off).
cv::Mat to_original_pixels(const cv::Mat& model_map, const io::ImageTransform& t, double scale = 1.0);

}  // namespace vge::pipeline
