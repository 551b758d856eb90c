#pragma once
// vggt/models/vggt.py VGGT: the aggregator, then the requested heads.
// Implemented: aggregator (with its DINOv2 patch embed), camera head, depth and
// point heads (DPT), track head (DPT features + BaseTrackerPredictor).
#include <set>
#include <vector>

#include "model/aggregator.h"
#include "model/config.h"
#include "model/heads/camera_head.h"
#include "model/heads/dpt_head.h"
#include "model/heads/track_head.h"
#include "model/weights.h"

namespace vge::model {

// Track queries for the track head: pixel coordinates (x, y) in frame 0, shape [N, 2].
struct QueryPoints {
  Shape shape;
  std::vector<float> xy;
};

// About n queries on a regular grid over a W×H frame (cells of equal size, points at the cell
// centres): what benchmarks, profiles and a reconstruction without chosen points track.
QueryPoints grid_query_points(int64_t n, int64_t W, int64_t H);

struct VggtOutputs {
  int64_t S = 0, H = 0, W = 0;
  std::vector<std::vector<float>> pose_enc_list;  // camera head: iterations × [S, 9]
  std::vector<float> pose_enc;                    // the last of pose_enc_list
  std::vector<float> depth, depth_conf;           // depth head: [S, H, W, 1], [S, H, W]
  std::vector<float> world_points, world_points_conf;  // point head: [S, H, W, 3], [S, H, W]
  int64_t N = 0;                                  // track head: number of query points
  std::vector<std::vector<float>> track_list;     // track head: iterations × [S, N, 2] pixels (x, y)
  std::vector<float> track;                       // the last of track_list
  std::vector<float> vis, conf;                   // track visibility / confidence (sigmoid): [S, N]
  std::vector<std::pair<std::string, double>> stage_seconds;  // wall time per module, in order
  DType layer_storage = DType::F32;  // how the aggregator's kept layer outputs were stored (layer_storage())
};

// The aggregator's kept layer outputs (4 × [S, P, 2C] for VGGT-1B's heads) are the largest tensors
// that live through the whole run: 1.09 GB at S = 32, 518×392, in fp32. They are stored in fp16
// (one rounding, ~5e-4 relative, before the heads read them) when in fp32 they would take more than
// a quarter of the device's memory budget and the device has 16-bit storage; otherwise fp32, as the
// official model. VGGT_EDGE_LAYER_STORAGE=fp32|fp16 overrides (fp32 where fp16 is not possible
// fails with a clear out-of-memory error instead).
DType layer_storage(Context& ctx, int64_t S, int64_t tokens_per_frame, int64_t C, size_t kept_layers);

class Vggt {
 public:
  Vggt(Weights& w, const VggtConfig& cfg, const HeadSet& heads);

  // images [S, 3, H, W] in [0, 1] (batch 1). With the track head on, query_points is
  // required (throws when missing or not [N, 2]); without it, it is ignored.
  // A capture (every intermediate, fixture tests) keeps fp32 layers.
  VggtOutputs forward(Recorder& rec, const TensorView& images, Capture* capture = nullptr,
                      const Progress& progress = {}, const QueryPoints* query_points = nullptr);

  // Aggregator list entries the requested heads read (camera: the last; DPT heads and the
  // track head's feature extractor: their intermediate_layer_idx), from the config.
  std::set<int64_t> layers_needed() const;

 private:
  // Modules are built in forward(): with streaming weights each one's tensors are
  // uploaded just before it runs and released right after.
  Weights& w_;
  VggtConfig cfg_;
  HeadSet heads_;
};

}  // namespace vge::model
