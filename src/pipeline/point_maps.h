#pragma once
// Every frame's world point per model pixel with its confidence: what points.ply and the
// COLMAP observations are both made of, from the depth head + cameras (unprojection) or
// the point head.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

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

struct PointMaps {
  int64_t S = 0, H = 0, W = 0;
  std::vector<float> xyz;   // [S, H, W, 3] world coordinates
  std::vector<float> conf;  // [S, H, W]

  const float* point(int64_t s, int64_t y, int64_t x) const { return xyz.data() + ((s * H + y) * W + x) * 3; }
  float confidence(int64_t s, int64_t y, int64_t x) const { return conf[size_t((s * H + y) * W + x)]; }
  // A finite point with a finite confidence of at least `min_confidence`.
  bool usable(int64_t s, int64_t y, int64_t x, double min_confidence) const;
};

// Throws vge::Error when the heads `source` needs did not run.
PointMaps world_point_maps(const model::VggtOutputs& out, const std::vector<FrameGeometry>& frames, PointSource source);

// The model input's colour at a pixel of frame s ([0, 1] floats -> 8 bits).
std::array<uint8_t, 3> pixel_rgb(const io::ImageBatch& batch, int64_t s, int64_t y, int64_t x);

}  // namespace vge::pipeline
