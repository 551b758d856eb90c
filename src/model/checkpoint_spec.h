#pragma once
// The checkpoint a config implies: every tensor of the official VGGT state_dict,
// named and shaped exactly as the official module tree registers it, in state_dict
// order (a module's own parameters first, then its children in construction order:
// aggregator, camera_head, point_head, depth_head, track_head). For the default
// config this is the released VGGT-1B checkpoint: 1797 tensors, 1,256,537,516
// parameters (tests/data/vggt1b_tensors.json). Official spellings are kept, e.g.
// track_head.tracker.updateformer.virual_tracks; DPT resize_layers.2 is an Identity
// and has no tensors.
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "model/config.h"
#include "runtime/dtype.h"

namespace vge::model {

// Top-level modules, in state_dict order.
enum class Part : uint8_t { Aggregator, Camera, Point, Depth, Track };
inline constexpr Part kAllParts[] = {Part::Aggregator, Part::Camera, Part::Point, Part::Depth, Part::Track};
const char* part_prefix(Part p);  // "aggregator", "camera_head", "point_head", "depth_head", "track_head"
// The part a tensor name belongs to by its first component; false for names outside all parts.
bool part_of(std::string_view tensor_name, Part& out);
// Whether `heads` asks for the part (the aggregator is always needed).
bool part_requested(Part p, const HeadSet& heads);

// What a tensor is, for initialisers and loaders that treat kinds alike.
enum class ParamKind : uint8_t {
  Weight,           // nn.Linear [out, in], nn.Conv2d [out, in, kh, kw], nn.MultiheadAttention in_proj_weight
  TransposedConv,   // nn.ConvTranspose2d weight [in, out, kh, kw]
  Bias,             // any bias
  NormWeight,       // LayerNorm / GroupNorm weight (gamma)
  NormBias,         // LayerNorm / GroupNorm bias (beta)
  LayerScale,       // LayerScale gamma (ls1 / ls2)
  Token,            // a free nn.Parameter: tokens, pos_embed, empty_pose_tokens, virtual tracks
};

struct TensorSpec {
  std::string name;
  Shape shape;
  Part part;
  ParamKind kind;
};

struct CheckpointSpec {
  std::vector<TensorSpec> tensors;  // state_dict order
  HeadSet heads;                    // heads the config enables (their tensors are in `tensors`)

  const TensorSpec* find(std::string_view name) const;
  int64_t num_parameters() const;
  int64_t num_parameters(Part p) const;
  // Parameters under a dotted prefix, e.g. "aggregator.patch_embed" or "track_head.tracker".
  int64_t num_parameters(std::string_view prefix) const;

  std::unordered_map<std::string, size_t> index;  // name -> position in tensors
};

// Throws ConfigError when the config is inconsistent (validate_config).
CheckpointSpec checkpoint_spec(const VggtConfig& cfg);

}  // namespace vge::model
