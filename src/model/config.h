#pragma once
// VGGT model configuration: every constructor argument of the official modules
// (facebookresearch/vggt @ e569633), grouped as the golden fixtures' config.json
// groups them, with the VGGT-1B values as defaults. Fields carry the official
// argument names; the comment on each struct names the module it configures and
// where it sits in the module tree. One code path serves tiny and full models: every
// shape the engine needs follows from this plus the checkpoint.
//
// Where VGGT.__init__ hard-codes a value (the DPT heads' output_dim, the track
// feature extractor's feature_only), the field still exists so a config that
// disagrees is caught by validate_config instead of silently ignored.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vggt_edge/error.h"

namespace vge::model {

// A config file that cannot be used; the message starts with the file and names the key.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// Which prediction heads: the forward pass runs these; checkpoints may omit the others.
struct HeadSet {
  bool camera = true, depth = true, point = true, track = true;

  static HeadSet all() { return {}; }
  static HeadSet none() { return {false, false, false, false}; }
  bool empty() const { return !camera && !depth && !point && !track; }
  bool contains(const HeadSet& o) const {
    return (camera || !o.camera) && (depth || !o.depth) && (point || !o.point) && (track || !o.track);
  }
  std::string to_string() const;  // "camera,depth,point,track" ("" when none)
  bool operator==(const HeadSet&) const = default;
};
// "camera,depth" (the CLI's --heads; "all" for every head). Throws vge::Error naming the unknown word.
HeadSet parse_heads(std::string_view list);

// aggregator.patch_embed: vggt/layers/vision_transformer.py DinoVisionTransformer as
// Aggregator.__build_patch_embed__ builds it (a DINOv2 ViT with register tokens).
struct DinoConfig {
  std::string arch = "DinoVisionTransformer (vit_large)";  // informational
  int64_t img_size = 518;          // img_size (passed down from VGGT)
  int64_t patch_size = 14;         // patch_size: PatchEmbed conv kernel and stride
  int64_t embed_dim = 1024;        // embed_dim (vit_large)
  int64_t depth = 24;              // depth: blocks.0 .. blocks.{depth-1}
  int64_t num_heads = 16;          // num_heads
  double mlp_ratio = 4.0;          // mlp_ratio: Mlp hidden = int(embed_dim * mlp_ratio)
  int64_t num_register_tokens = 4; // num_register_tokens (passed by the Aggregator)
  std::string block_fn = "NestedTensorBlock(attn_class=MemEffAttention)";  // informational
  std::string ffn_layer = "mlp";   // ffn_layer: only "mlp" (fc1/fc2) is supported, not swiglu
  bool qkv_bias = true;            // qkv_bias
  bool proj_bias = true;           // proj_bias
  bool ffn_bias = true;            // ffn_bias
  bool qk_norm = false;            // qk_norm (DINO: off)
  std::optional<double> init_values = 1.0;  // init_values: LayerScale ls1/ls2 exist iff set and non-zero
  bool interpolate_antialias = true;        // interpolate_antialias: bicubic pos-embed resize with antialias
  double interpolate_offset = 0.0;          // interpolate_offset
  int64_t block_chunks = 0;                 // block_chunks: 0 = flat blocks.N names
  double layernorm_eps = 1e-6;              // eps of every LayerNorm inside DINO (norm_layer partial)

  // Patch grid of pos_embed (rows, cols): img_size // patch_size, as PatchEmbed computes it.
  std::array<int64_t, 2> pos_embed_grid() const { return {img_size / patch_size, img_size / patch_size}; }
};

// aggregator: vggt/models/aggregator.py Aggregator (frame/global alternating attention).
struct AggregatorConfig {
  int64_t img_size = 518;           // img_size
  int64_t patch_size = 14;          // patch_size
  int64_t embed_dim = 1024;         // embed_dim: C; the output list entries have 2C channels
  int64_t depth = 24;               // depth: frame_blocks.N and global_blocks.N, N < depth
  int64_t num_heads = 16;           // num_heads
  double mlp_ratio = 4.0;           // mlp_ratio
  int64_t num_register_tokens = 4;  // num_register_tokens: register_token [1, 2, R, C]
  std::string block_fn = "Block";   // block_fn: vggt/layers/block.py Block (the only one supported)
  bool qkv_bias = true;             // qkv_bias
  bool proj_bias = true;            // proj_bias
  bool ffn_bias = true;             // ffn_bias
  std::string patch_embed = "dinov2_vitl14_reg";  // patch_embed: which DINOv2 factory (dino section has its values)
  std::vector<std::string> aa_order = {"frame", "global"};  // aa_order: attention types per step
  int64_t aa_block_size = 1;        // aa_block_size: blocks of each type per step
  bool qk_norm = true;              // qk_norm: LayerNorm(head_dim) on q and k, before RoPE
  double rope_freq = 100;           // rope_freq: 2D RoPE base frequency (<= 0: no RoPE)
  std::optional<double> init_values = 0.01;  // init_values: LayerScale gamma
  double layernorm_eps = 1e-5;      // eps of the blocks' LayerNorms (nn.LayerNorm default)

  // Token index of the first patch: camera token + register tokens.
  int64_t patch_start_idx() const { return 1 + num_register_tokens; }
};

// camera_head: vggt/heads/camera_head.py CameraHead.
struct CameraHeadConfig {
  int64_t dim_in = 2048;            // dim_in = 2 * aggregator.embed_dim
  int64_t trunk_depth = 4;          // trunk_depth: trunk.0 .. trunk.{trunk_depth-1}
  std::string pose_encoding_type = "absT_quaR_FoV";  // pose_encoding_type: 9 values [t(3), quat xyzw(4), fov_h, fov_w]
  int64_t num_heads = 16;           // num_heads
  double mlp_ratio = 4.0;           // mlp_ratio
  std::optional<double> init_values = 0.01;  // init_values: trunk LayerScale
  std::string trans_act = "linear"; // trans_act
  std::string quat_act = "linear";  // quat_act
  std::string fl_act = "relu";      // fl_act (FoV)
  int64_t num_iterations = 4;       // forward(num_iterations=4): refinement iterations

  static constexpr int64_t kTargetDim = 9;  // target_dim for absT_quaR_FoV
};

// depth_head, point_head and track_head.feature_extractor: vggt/heads/dpt_head.py DPTHead.
struct DptHeadConfig {
  int64_t dim_in = 2048;            // dim_in = 2 * aggregator.embed_dim
  int64_t patch_size = 14;          // patch_size
  int64_t output_dim = 4;           // output_dim: channels of scratch.output_conv2.2 (value(s) + confidence)
  std::string activation = "inv_log";      // activation of the value channels
  std::string conf_activation = "expp1";   // conf_activation of the last channel
  int64_t features = 256;           // features: width of scratch.* (layerN_rn, refinenetN)
  std::vector<int64_t> out_channels = {256, 512, 1024, 1024};        // out_channels: projects.N widths
  std::vector<int64_t> intermediate_layer_idx = {4, 11, 17, 23};     // aggregator output list entries read
  bool pos_embed = true;            // pos_embed: uv sin/cos embedding added
  bool feature_only = false;        // feature_only: no output_conv2, output_conv1 keeps `features` channels
  int64_t down_ratio = 1;           // down_ratio: output resolution divisor
  int64_t frames_chunk_size = 8;    // forward(frames_chunk_size=8)

  static DptHeadConfig depth_1b();           // VGGT.__init__: output_dim=2, activation="exp"
  static DptHeadConfig point_1b();           // VGGT.__init__: output_dim=4, activation="inv_log"
  static DptHeadConfig track_features_1b();  // TrackHead.__init__: features=128, feature_only, down_ratio=2, no pos_embed
};

// track_head: vggt/heads/track_head.py TrackHead (arguments it forwards to its parts).
struct TrackHeadConfig {
  int64_t dim_in = 2048;            // dim_in = 2 * aggregator.embed_dim
  int64_t patch_size = 14;          // patch_size
  int64_t features = 128;           // features: feature extractor width = tracker latent_dim
  int64_t iters = 4;                // iters: tracker refinement iterations
  bool predict_conf = true;         // predict_conf
  int64_t stride = 2;               // stride
  int64_t corr_levels = 7;          // corr_levels: correlation pyramid levels
  int64_t corr_radius = 4;          // corr_radius
  int64_t hidden_size = 384;        // hidden_size: tracker transformer width
};

// track_head.tracker: vggt/heads/track_modules/base_track_predict.py BaseTrackerPredictor
// and its EfficientUpdateFormer (track_head.tracker.updateformer).
struct TrackerConfig {
  int64_t stride = 2;               // stride
  int64_t corr_levels = 7;          // corr_levels
  int64_t corr_radius = 4;          // corr_radius
  int64_t latent_dim = 128;         // latent_dim (= TrackHead features)
  int64_t hidden_size = 384;        // hidden_size
  bool use_spaceatt = true;         // use_spaceatt: virtual tracks and the space blocks exist
  int64_t depth = 6;                // depth: time blocks (and each kind of space block)
  int64_t max_scale = 518;          // max_scale
  bool predict_conf = true;         // predict_conf: conf_predictor exists
  // Fixed by the reference code (config.json records them under fixed_by_reference_code):
  int64_t updateformer_num_heads = 8;   // EfficientUpdateFormer num_heads
  int64_t num_virtual_tracks = 64;      // EfficientUpdateFormer num_virtual_tracks
  double updateformer_mlp_ratio = 4.0;  // EfficientUpdateFormer mlp_ratio

  // Token width entering the update transformer: 3 * latent_dim + 4 (388 for 1B).
  int64_t transformer_dim() const { return 3 * latent_dim + 4; }
  // flow_head outputs: latent_dim feature update + 2 coordinate deltas.
  int64_t flow_head_out() const { return latent_dim + 2; }
  // corr_mlp input: corr_levels * (2 * corr_radius + 1)^2.
  int64_t corr_dim() const { return corr_levels * (2 * corr_radius + 1) * (2 * corr_radius + 1); }
};

// The whole model: vggt/models/vggt.py VGGT plus the parts it constructs.
struct VggtConfig {
  std::string name = "vggt-1b";     // the fixture's name, or "vggt-1b" for the built-in defaults
  int64_t img_size = 518;           // VGGT img_size
  int64_t patch_size = 14;          // VGGT patch_size
  int64_t embed_dim = 1024;         // VGGT embed_dim
  bool enable_camera = true;        // enable_camera
  bool enable_point = true;         // enable_point
  bool enable_depth = true;         // enable_depth
  bool enable_track = true;         // enable_track

  DinoConfig dino;
  AggregatorConfig aggregator;
  CameraHeadConfig camera_head;
  DptHeadConfig depth_head = DptHeadConfig::depth_1b();
  DptHeadConfig point_head = DptHeadConfig::point_1b();
  TrackHeadConfig track_head;
  DptHeadConfig track_feature_extractor = DptHeadConfig::track_features_1b();
  TrackerConfig tracker;

  HeadSet enabled_heads() const { return {enable_camera, enable_depth, enable_point, enable_track}; }
};

// The VGGT-1B configuration of the released checkpoint (all defaults).
inline VggtConfig vggt_1b_config() { return {}; }

// Reads the golden-fixture format (tests/data/golden/tiny-a/config.json): sections
// vggt, dino, aggregator, camera_head, depth_head, point_head, track_head,
// track_feature_extractor, tracker. A missing section or key keeps its VGGT-1B
// default; an unknown key or a value of the wrong type in a section is an error
// (a typo must not fall back to a default silently). Other top-level keys (fixture
// metadata: seed, inputs, observed, ...) are ignored. The result is validated.
VggtConfig load_config(const std::filesystem::path& path);
// Same from text; `source` names it in errors.
VggtConfig parse_config(std::string_view json_text, std::string_view source);

// Cross-section consistency the official constructors imply (img/patch/embed sizes
// agree, dim_in = 2 * embed_dim, intermediate layers exist, supported variants, ...).
// Throws ConfigError "<source>: <key>: <problem>".
void validate_config(const VggtConfig& cfg, std::string_view source);

}  // namespace vge::model
