#pragma once
// Multi-view tracks for the COLMAP export: 3D points, each with the pixels of the frames
// that see it, so bundle adjustment has observations to work with (a point seen once
// constrains nothing). Two sources:
//  * the track head, when it ran: each query's predicted positions where it is visible,
//    the 3D point from the query frame's point map (as the official demo_colmap.py with BA);
//  * otherwise VGGT's own point maps, matched across frames (the official demo writes each
//    point with its source pixel only and says "do NOT use this for BA"; matching gives
//    tracks BA can use): every confident pixel block of a frame seeds a point, which is
//    projected into every other frame; there the pixel near the projection whose own
//    predicted 3D point is closest is an observation when the two points agree (within a
//    fraction of the depth: a different surface or an occluder does not). Each block of a
//    frame holds at most one observation, so a surface seen in several frames becomes one
//    point with several observations, not one point per frame.
// Views are in model pixels here; colmap_export.h converts them to the original pixels and
// keeps those the final 3D point reprojects onto.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "io/preprocess.h"
#include "model/vggt.h"
#include "pipeline/frame_geometry.h"
#include "pipeline/point_maps.h"

namespace vge::pipeline {

struct TrackView {
  int64_t frame = 0;
  double x = 0, y = 0;  // model pixels (column, row index convention of the cameras)
};

struct SceneTrack {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{0, 0, 0};
  std::vector<TrackView> views;  // at most one per frame
};

struct PointMapMatching {
  double min_confidence = 0;  // pixels below it neither seed points nor observe them
  int cell = 8;               // model pixels: one observation per cell x cell block of a frame
  int search_radius = 2;      // model pixels around the projection searched for the match
  double max_gap = 0.05;      // matched points at most this fraction of the depth apart
};

// Tracks with two or more views, the point the mean of the matched frames' points.
std::vector<SceneTrack> tracks_from_point_maps(const PointMaps& maps, const io::ImageBatch& batch,
                                               const std::vector<FrameGeometry>& frames, const PointMapMatching& m);

// The official demo_colmap.py's visibility threshold (vis_thresh = 0.2).
constexpr double kTrackMinVisibility = 0.2;

// One track per query of the track head (out.track [S, N, 2], out.vis [S, N]; frame 0 is the
// query frame): views where visibility >= min_visibility inside the image content, the 3D
// point from frame 0's point map at the query's pixel (which is then its view in frame 0).
// Tracks with fewer than two views are left out.
std::vector<SceneTrack> tracks_from_track_head(const model::VggtOutputs& out, const PointMaps& maps,
                                               const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                                               double min_visibility = kTrackMinVisibility);

}  // namespace vge::pipeline
