// Generates the state_dict layout module by module. Each helper mirrors one
// official module's __init__ (which submodules it creates, in which order, with
// which shapes); the comments name the file in facebookresearch/vggt.
#include "model/checkpoint_spec.h"

namespace vge::model {

const char* part_prefix(Part p) {
  switch (p) {
    case Part::Aggregator: return "aggregator";
    case Part::Camera: return "camera_head";
    case Part::Point: return "point_head";
    case Part::Depth: return "depth_head";
    case Part::Track: return "track_head";
  }
  return "?";
}

bool part_of(std::string_view name, Part& out) {
  const std::string_view first = name.substr(0, name.find('.'));
  for (Part p : kAllParts)
    if (first == part_prefix(p)) {
      out = p;
      return true;
    }
  return false;
}

bool part_requested(Part p, const HeadSet& h) {
  switch (p) {
    case Part::Aggregator: return true;
    case Part::Camera: return h.camera;
    case Part::Point: return h.point;
    case Part::Depth: return h.depth;
    case Part::Track: return h.track;
  }
  return false;
}

namespace {

// Python's int(dim * mlp_ratio): truncation.
int64_t mlp_hidden(int64_t dim, double ratio) { return int64_t(double(dim) * ratio); }

// Python truthiness, as vggt/layers/block.py: `LayerScale(...) if init_values else nn.Identity()`.
bool has_layer_scale(const std::optional<double>& init_values) { return init_values && *init_values != 0.0; }

class Builder {
 public:
  Builder(std::vector<TensorSpec>& out, Part part) : out_(out), part_(part) {}

  void add(const std::string& name, Shape shape, ParamKind kind) { out_.push_back({name, std::move(shape), part_, kind}); }

  // nn.Linear(in, out, bias)
  void linear(const std::string& p, int64_t in, int64_t out, bool bias = true) {
    add(p + ".weight", {out, in}, ParamKind::Weight);
    if (bias) add(p + ".bias", {out}, ParamKind::Bias);
  }
  // nn.LayerNorm(dim) / nn.GroupNorm(groups, dim): affine weight and bias.
  void norm(const std::string& p, int64_t dim) {
    add(p + ".weight", {dim}, ParamKind::NormWeight);
    add(p + ".bias", {dim}, ParamKind::NormBias);
  }
  // nn.Conv2d(in, out, k, bias)
  void conv(const std::string& p, int64_t in, int64_t out, int64_t k, bool bias = true) {
    add(p + ".weight", {out, in, k, k}, ParamKind::Weight);
    if (bias) add(p + ".bias", {out}, ParamKind::Bias);
  }
  // nn.ConvTranspose2d(in, out, k): weight is [in, out, k, k].
  void conv_transpose(const std::string& p, int64_t in, int64_t out, int64_t k) {
    add(p + ".weight", {in, out, k, k}, ParamKind::TransposedConv);
    add(p + ".bias", {out}, ParamKind::Bias);
  }
  // vggt/layers/mlp.py Mlp: fc1, fc2.
  void mlp(const std::string& p, int64_t in, int64_t hidden, int64_t out, bool bias = true) {
    linear(p + ".fc1", in, hidden, bias);
    linear(p + ".fc2", hidden, out, bias);
  }
  // vggt/layers/attention.py Attention: qkv, q_norm, k_norm (LayerNorm(head_dim) when qk_norm), proj.
  void attention(const std::string& p, int64_t dim, int64_t heads, bool qkv_bias, bool proj_bias, bool qk_norm) {
    linear(p + ".qkv", dim, 3 * dim, qkv_bias);
    if (qk_norm) {
      norm(p + ".q_norm", dim / heads);
      norm(p + ".k_norm", dim / heads);
    }
    linear(p + ".proj", dim, dim, proj_bias);
  }
  // vggt/layers/block.py Block (and NestedTensorBlock): norm1, attn, ls1, norm2, mlp, ls2.
  struct BlockArgs {
    int64_t dim, num_heads;
    double mlp_ratio;
    bool qkv_bias = true, proj_bias = true, ffn_bias = true, qk_norm = false;
    std::optional<double> init_values;
  };
  void block(const std::string& p, const BlockArgs& a) {
    const bool ls = has_layer_scale(a.init_values);
    norm(p + ".norm1", a.dim);
    attention(p + ".attn", a.dim, a.num_heads, a.qkv_bias, a.proj_bias, a.qk_norm);
    if (ls) add(p + ".ls1.gamma", {a.dim}, ParamKind::LayerScale);
    norm(p + ".norm2", a.dim);
    mlp(p + ".mlp", a.dim, mlp_hidden(a.dim, a.mlp_ratio), a.dim, a.ffn_bias);
    if (ls) add(p + ".ls2.gamma", {a.dim}, ParamKind::LayerScale);
  }
  // nn.MultiheadAttention(dim, heads): packed in_proj, out_proj.
  void multihead_attention(const std::string& p, int64_t dim) {
    add(p + ".in_proj_weight", {3 * dim, dim}, ParamKind::Weight);
    add(p + ".in_proj_bias", {3 * dim}, ParamKind::Bias);
    linear(p + ".out_proj", dim, dim);
  }

 private:
  std::vector<TensorSpec>& out_;
  Part part_;
};

// vggt/layers/vision_transformer.py DinoVisionTransformer (block_chunks = 0).
void dino(Builder& b, const std::string& p, const DinoConfig& d) {
  const auto grid = d.pos_embed_grid();
  const int64_t C = d.embed_dim;
  b.add(p + ".cls_token", {1, 1, C}, ParamKind::Token);
  b.add(p + ".pos_embed", {1, grid[0] * grid[1] + 1, C}, ParamKind::Token);  // +1: the cls position
  if (d.num_register_tokens > 0) b.add(p + ".register_tokens", {1, d.num_register_tokens, C}, ParamKind::Token);
  b.add(p + ".mask_token", {1, C}, ParamKind::Token);  // unused at inference, but in the state_dict
  b.conv(p + ".patch_embed.proj", 3, C, d.patch_size);
  for (int64_t i = 0; i < d.depth; ++i)
    b.block(p + ".blocks." + std::to_string(i),
            {C, d.num_heads, d.mlp_ratio, d.qkv_bias, d.proj_bias, d.ffn_bias, d.qk_norm, d.init_values});
  b.norm(p + ".norm", C);
}

// vggt/models/aggregator.py Aggregator.
void aggregator(Builder& b, const VggtConfig& cfg) {
  const auto& a = cfg.aggregator;
  const int64_t C = a.embed_dim;
  // Leading dim 2: index 0 for the first frame, 1 for all others.
  b.add("aggregator.camera_token", {1, 2, 1, C}, ParamKind::Token);
  b.add("aggregator.register_token", {1, 2, a.num_register_tokens, C}, ParamKind::Token);
  dino(b, "aggregator.patch_embed", cfg.dino);
  const Builder::BlockArgs args{C, a.num_heads, a.mlp_ratio, a.qkv_bias, a.proj_bias, a.ffn_bias, a.qk_norm, a.init_values};
  for (int64_t i = 0; i < a.depth; ++i) b.block("aggregator.frame_blocks." + std::to_string(i), args);
  for (int64_t i = 0; i < a.depth; ++i) b.block("aggregator.global_blocks." + std::to_string(i), args);
}

// vggt/heads/camera_head.py CameraHead.
void camera_head(Builder& b, const CameraHeadConfig& h) {
  const std::string p = "camera_head";
  const int64_t D = h.dim_in, T = CameraHeadConfig::kTargetDim;
  b.add(p + ".empty_pose_tokens", {1, 1, T}, ParamKind::Token);
  for (int64_t i = 0; i < h.trunk_depth; ++i)
    b.block(p + ".trunk." + std::to_string(i), {D, h.num_heads, h.mlp_ratio, true, true, true, false, h.init_values});
  b.norm(p + ".token_norm", D);
  b.norm(p + ".trunk_norm", D);
  b.linear(p + ".embed_pose", T, D);
  b.linear(p + ".poseLN_modulation.1", D, 3 * D);  // Sequential(SiLU, Linear): index 1
  // adaln_norm: LayerNorm(elementwise_affine=False), no tensors.
  b.mlp(p + ".pose_branch", D, D / 2, T);
}

// vggt/heads/dpt_head.py DPTHead (+ _make_scratch, _make_fusion_block).
void dpt_head(Builder& b, const std::string& p, const DptHeadConfig& d) {
  const auto& oc = d.out_channels;
  const int64_t F = d.features;
  b.norm(p + ".norm", d.dim_in);
  for (size_t i = 0; i < 4; ++i) b.conv(p + ".projects." + std::to_string(i), d.dim_in, oc[i], 1);
  b.conv_transpose(p + ".resize_layers.0", oc[0], oc[0], 4);  // x4 upsample
  b.conv_transpose(p + ".resize_layers.1", oc[1], oc[1], 2);  // x2 upsample
  // resize_layers.2: nn.Identity
  b.conv(p + ".resize_layers.3", oc[3], oc[3], 3);            // stride-2 downsample
  for (size_t i = 0; i < 4; ++i)
    b.conv(p + ".scratch.layer" + std::to_string(i + 1) + "_rn", oc[i], F, 3, /*bias=*/false);
  for (int r = 1; r <= 4; ++r) {
    const std::string f = p + ".scratch.refinenet" + std::to_string(r);
    b.conv(f + ".out_conv", F, F, 1);
    // FeatureFusionBlock(has_residual=False) for refinenet4: no resConfUnit1.
    for (int u = r == 4 ? 2 : 1; u <= 2; ++u) {
      const std::string rcu = f + ".resConfUnit" + std::to_string(u);
      b.conv(rcu + ".conv1", F, F, 3);
      b.conv(rcu + ".conv2", F, F, 3);
    }
  }
  if (d.feature_only) {
    b.conv(p + ".scratch.output_conv1", F, F, 3);
  } else {
    b.conv(p + ".scratch.output_conv1", F, F / 2, 3);
    // Sequential(Conv2d(F/2, 32, 3), ReLU, Conv2d(32, output_dim, 1)): indices 0 and 2.
    constexpr int64_t kHeadFeatures2 = 32;
    b.conv(p + ".scratch.output_conv2.0", F / 2, kHeadFeatures2, 3);
    b.conv(p + ".scratch.output_conv2.2", kHeadFeatures2, d.output_dim, 1);
  }
}

// vggt/heads/track_modules/blocks.py AttnBlock / CrossAttnBlock.
void attn_block(Builder& b, const std::string& p, int64_t dim, double mlp_ratio) {
  b.norm(p + ".norm1", dim);
  b.norm(p + ".norm2", dim);
  b.multihead_attention(p + ".attn", dim);
  b.mlp(p + ".mlp", dim, mlp_hidden(dim, mlp_ratio), dim);
}
void cross_attn_block(Builder& b, const std::string& p, int64_t dim, double mlp_ratio) {
  b.norm(p + ".norm1", dim);
  b.norm(p + ".norm_context", dim);
  b.norm(p + ".norm2", dim);
  b.multihead_attention(p + ".cross_attn", dim);
  b.mlp(p + ".mlp", dim, mlp_hidden(dim, mlp_ratio), dim);
}

// vggt/heads/track_modules/base_track_predict.py BaseTrackerPredictor and
// vggt/heads/track_modules/blocks.py EfficientUpdateFormer.
void tracker(Builder& b, const std::string& p, const TrackerConfig& t) {
  const int64_t L = t.latent_dim, H = t.hidden_size, T = t.transformer_dim();
  b.add(p + ".query_ref_token", {1, 2, T}, ParamKind::Token);
  b.mlp(p + ".corr_mlp", t.corr_dim(), H, L);
  const std::string u = p + ".updateformer";
  if (t.use_spaceatt) b.add(u + ".virual_tracks", {1, t.num_virtual_tracks, 1, H}, ParamKind::Token);  // sic
  b.norm(u + ".input_norm", T);
  b.linear(u + ".input_transform", T, H);
  b.norm(u + ".output_norm", H);
  b.linear(u + ".flow_head", H, t.flow_head_out());
  for (int64_t i = 0; i < t.depth; ++i) attn_block(b, u + ".time_blocks." + std::to_string(i), H, t.updateformer_mlp_ratio);
  if (t.use_spaceatt) {
    for (int64_t i = 0; i < t.depth; ++i)
      attn_block(b, u + ".space_virtual_blocks." + std::to_string(i), H, t.updateformer_mlp_ratio);
    for (int64_t i = 0; i < t.depth; ++i)
      cross_attn_block(b, u + ".space_point2virtual_blocks." + std::to_string(i), H, t.updateformer_mlp_ratio);
    for (int64_t i = 0; i < t.depth; ++i)
      cross_attn_block(b, u + ".space_virtual2point_blocks." + std::to_string(i), H, t.updateformer_mlp_ratio);
  }
  b.norm(p + ".fmap_norm", L);   // LayerNorm
  b.norm(p + ".ffeat_norm", L);  // GroupNorm(1, L)
  b.linear(p + ".ffeat_updater.0", L, L);  // Sequential(Linear, GELU)
  b.linear(p + ".vis_predictor.0", L, 1);
  if (t.predict_conf) b.linear(p + ".conf_predictor.0", L, 1);
}

}  // namespace

CheckpointSpec checkpoint_spec(const VggtConfig& cfg) {
  validate_config(cfg, cfg.name);
  CheckpointSpec spec;
  spec.heads = cfg.enabled_heads();
  auto& out = spec.tensors;
  {
    Builder b(out, Part::Aggregator);
    aggregator(b, cfg);
  }
  if (cfg.enable_camera) {
    Builder b(out, Part::Camera);
    camera_head(b, cfg.camera_head);
  }
  if (cfg.enable_point) {
    Builder b(out, Part::Point);
    dpt_head(b, "point_head", cfg.point_head);
  }
  if (cfg.enable_depth) {
    Builder b(out, Part::Depth);
    dpt_head(b, "depth_head", cfg.depth_head);
  }
  if (cfg.enable_track) {
    Builder b(out, Part::Track);
    dpt_head(b, "track_head.feature_extractor", cfg.track_feature_extractor);
    tracker(b, "track_head.tracker", cfg.tracker);
  }
  // The config's integers are bounded where they are read (config_json.cpp), their products
  // are not: a tensor no checkpoint could hold is refused before numel() (num_parameters, memory
  // plans) overflows. 2^40 elements is 4 TB as fp32; VGGT-1B's largest has 2^22.
  constexpr int64_t kMaxTensorElements = int64_t(1) << 40;
  for (const auto& t : out) {
    int64_t n = 1;
    for (int64_t d : t.shape)
      if (d < 0 || __builtin_mul_overflow(n, d, &n) || n > kMaxTensorElements)
        throw ConfigError(cfg.name + ": " + t.name + " would have shape " + shape_string(t.shape) +
                          ", more than 2^40 elements");
  }
  for (size_t i = 0; i < out.size(); ++i) spec.index.emplace(out[i].name, i);
  return spec;
}

const TensorSpec* CheckpointSpec::find(std::string_view name) const {
  const auto it = index.find(std::string(name));
  return it == index.end() ? nullptr : &tensors[it->second];
}

int64_t CheckpointSpec::num_parameters() const {
  int64_t n = 0;
  for (const auto& t : tensors) n += numel(t.shape);
  return n;
}

int64_t CheckpointSpec::num_parameters(Part p) const {
  int64_t n = 0;
  for (const auto& t : tensors)
    if (t.part == p) n += numel(t.shape);
  return n;
}

int64_t CheckpointSpec::num_parameters(std::string_view prefix) const {
  int64_t n = 0;
  for (const auto& t : tensors) {
    const std::string_view name = t.name;
    if (name.starts_with(prefix) && (name.size() == prefix.size() || name[prefix.size()] == '.')) n += numel(t.shape);
  }
  return n;
}

}  // namespace vge::model
