#pragma once
// reconstruct's colmap/: a sparse model bundle adjustment can start from
// (`colmap bundle_adjuster --input_path colmap --output_path ...`):
//   cameras   PINHOLE at the original image resolution, one per frame (VGGT predicts
//             intrinsics per frame) or, with shared_camera, one per distinct image size
//   images    world-to-camera poses (qw first), with their 2D observations
//   points3D  the tracked points (colmap_tracks.h): the track head's when it ran, else
//             VGGT's point maps matched across frames; each with two or more observations
// Observations are in original pixels, in the cameras' convention (pixel (u, v) = column,
// row index, principal point at W/2: VGGT's; COLMAP's pixel centres sit at +0.5, a shift
// every frame shares, which bundle adjustment does not see). An observation is kept only
// when the point reprojects onto it within kColmapMaxReprojectionErrorModelPx model pixels
// (in a frame's original pixels: that divided by its preprocessing scale) with the frame's
// own predicted camera (the camera written, unless shared: a shared camera's intrinsics are
// the mean of the frames', and how far each frame's are from it is for bundle adjustment to
// absorb, not a reason to drop the frame's outer observations); each point's ERROR is the
// mean reprojection error with the cameras written (original pixels), as COLMAP defines it.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/colmap.h"
#include "io/frames.h"
#include "pipeline/colmap_tracks.h"

namespace vge::pipeline {

// In model pixels, because that is the resolution VGGT measures at: a pixel of a 518-wide
// model input is 3.7 pixels of a 1920-wide frame. 3 = the matching search radius (2) plus
// a pixel. For 640-wide frames it is 3.7 original pixels, near COLMAP's own mapper filter
// (filter_max_reproj_error = 4 px); the official demo_colmap.py allows 8 px at 1024 (4 at 518).
constexpr double kColmapMaxReprojectionErrorModelPx = 3.0;

struct ColmapOptions {
  io::ColmapFormat format = io::ColmapFormat::Text;
  bool shared_camera = false;
};

struct ColmapExportSummary {
  std::vector<std::string> files;  // relative to the output folder ("colmap/cameras.txt", ...)
  nlohmann::json report;           // report.json's "colmap"
  size_t points = 0;
};

// Writes `folder`/colmap/. `min_confidence`: the point cloud's threshold (pixels below it
// make no point). Warns (warn) for a camera whose focal length is not a positive number
// (<= 0, inf, NaN: random or broken weights), which COLMAP cannot use, and writes it as
// predicted.
ColmapExportSummary write_colmap_export(const std::filesystem::path& folder, const model::VggtOutputs& out,
                                        const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                                        const PointMaps& maps, double min_confidence, const ColmapOptions& options,
                                        const io::WarningSink& warn);

// The tracks as COLMAP points and observations of `model` (whose images are the frames in
// order): views converted to original pixels, kept when within max_error_model_px of the
// point's reprojection (see above), points with fewer than two kept views left out. Returns
// the views dropped.
size_t add_tracks_to_model(io::ColmapModel& model, const std::vector<SceneTrack>& tracks,
                           const std::vector<FrameGeometry>& frames,
                           double max_error_model_px = kColmapMaxReprojectionErrorModelPx);

// A frame's tolerance in its original pixels.
double max_reprojection_error_px(const FrameGeometry& frame, double max_error_model_px = kColmapMaxReprojectionErrorModelPx);

}  // namespace vge::pipeline
