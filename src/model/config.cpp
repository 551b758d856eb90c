// VGGT-1B defaults that differ per DPT head, the head list, and the consistency
// checks between config sections.
#include "model/config.h"

#include <algorithm>
#include <cstdio>

namespace vge::model {

DptHeadConfig DptHeadConfig::depth_1b() {
  DptHeadConfig c;
  c.output_dim = 2;
  c.activation = "exp";
  return c;
}

DptHeadConfig DptHeadConfig::point_1b() { return {}; }

DptHeadConfig DptHeadConfig::track_features_1b() {
  DptHeadConfig c;
  c.features = 128;
  c.feature_only = true;
  c.down_ratio = 2;
  c.pos_embed = false;
  return c;
}

std::string HeadSet::to_string() const {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (on) s += (s.empty() ? "" : ",") + std::string(name);
  };
  add(camera, "camera");
  add(depth, "depth");
  add(point, "point");
  add(track, "track");
  return s;
}

HeadSet parse_heads(std::string_view list) {
  HeadSet h = HeadSet::none();
  size_t pos = 0;
  while (pos <= list.size()) {
    const size_t comma = std::min(list.find(',', pos), list.size());
    const std::string_view word = list.substr(pos, comma - pos);
    if (word == "camera") h.camera = true;
    else if (word == "depth") h.depth = true;
    else if (word == "point") h.point = true;
    else if (word == "track") h.track = true;
    else if (word == "all") h = HeadSet::all();
    else
      throw UsageError("heads '" + std::string(list) + "': unknown head '" + std::string(word) +
                  "' (camera, depth, point, track or all)");
    pos = comma + 1;
  }
  return h;
}

namespace {

constexpr double kMaxMlpRatio = 64;
constexpr int64_t kMaxDepth = 1024;

// Collects the source name so each check is one line.
struct Checker {
  std::string_view source;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(std::string(source) + ": " + key + ": " + what);
  }
  void positive(const std::string& key, int64_t v) const {
    if (v <= 0) fail(key, "must be positive, got " + std::to_string(v));
  }
  void equal(const std::string& key, int64_t got, const std::string& other, int64_t want) const {
    if (got != want) fail(key, "is " + std::to_string(got) + ", expected " + other + " = " + std::to_string(want));
  }
  void divisible(const std::string& key, int64_t dim, const std::string& heads_key, int64_t heads) const {
    positive(key, dim);
    positive(heads_key, heads);
    if (dim % heads != 0)
      fail(key, std::to_string(dim) + " is not divisible by " + heads_key + " = " + std::to_string(heads));
  }
  // Python's int(dim * mlp_ratio) sizes a layer: a ratio must be a plain positive number.
  void ratio(const std::string& key, double v) const {
    if (!(v > 0 && v <= kMaxMlpRatio)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      fail(key, "must be in (0, " + std::to_string(int(kMaxMlpRatio)) + "], got " + buf);
    }
  }
  // Blocks are listed one by one in the checkpoint: a depth beyond this is no model.
  void depth(const std::string& key, int64_t v) const {
    positive(key, v);
    if (v > kMaxDepth) fail(key, std::to_string(v) + " blocks, more than " + std::to_string(kMaxDepth));
  }
  void one_of(const std::string& key, const std::string& v, std::initializer_list<const char*> allowed) const {
    std::string list;
    for (const char* a : allowed) {
      if (v == a) return;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    fail(key, "'" + v + "' is not supported (" + list + ")");
  }
};

void check_dpt(const Checker& c, const std::string& s, const DptHeadConfig& d, const VggtConfig& cfg) {
  c.equal(s + ".dim_in", d.dim_in, "2 * aggregator.embed_dim", 2 * cfg.aggregator.embed_dim);
  c.equal(s + ".patch_size", d.patch_size, "vggt.patch_size", cfg.patch_size);
  c.positive(s + ".features", d.features);
  if (!d.feature_only && d.features % 2 != 0)
    c.fail(s + ".features", "must be even (output_conv1 has features / 2 channels), got " + std::to_string(d.features));
  // resize_layers has exactly four entries (x4, x2, identity, /2), one per projected layer.
  if (d.out_channels.size() != 4) c.fail(s + ".out_channels", "must have 4 entries");
  for (size_t i = 0; i < 4; ++i) c.positive(s + ".out_channels[" + std::to_string(i) + "]", d.out_channels[i]);
  if (d.intermediate_layer_idx.size() != 4) c.fail(s + ".intermediate_layer_idx", "must have 4 entries");
  for (int64_t idx : d.intermediate_layer_idx)
    if (idx < 0 || idx >= cfg.aggregator.depth)
      c.fail(s + ".intermediate_layer_idx",
             std::to_string(idx) + " is not an aggregator output (0 .. " + std::to_string(cfg.aggregator.depth - 1) + ")");
  c.positive(s + ".down_ratio", d.down_ratio);
  c.positive(s + ".frames_chunk_size", d.frames_chunk_size);
  if (!d.feature_only) {
    c.positive(s + ".output_dim", d.output_dim);
    // vggt/heads/head_act.py activate_head
    c.one_of(s + ".activation", d.activation, {"norm_exp", "norm", "exp", "relu", "inv_log", "xy_inv_log", "sigmoid", "linear"});
    c.one_of(s + ".conf_activation", d.conf_activation, {"expp1", "expp0", "sigmoid"});
  }
}

}  // namespace

void validate_config(const VggtConfig& cfg, std::string_view source) {
  const Checker c{source};
  const auto& d = cfg.dino;
  const auto& a = cfg.aggregator;

  c.positive("vggt.patch_size", cfg.patch_size);
  c.positive("vggt.img_size", cfg.img_size);
  c.equal("aggregator.img_size", a.img_size, "vggt.img_size", cfg.img_size);
  c.equal("aggregator.patch_size", a.patch_size, "vggt.patch_size", cfg.patch_size);
  c.equal("aggregator.embed_dim", a.embed_dim, "vggt.embed_dim", cfg.embed_dim);
  if (cfg.img_size < cfg.patch_size) c.fail("vggt.img_size", "is smaller than vggt.patch_size");

  // DINO: the aggregator concatenates its patch tokens with the camera/register tokens.
  c.equal("dino.img_size", d.img_size, "aggregator.img_size", a.img_size);
  c.equal("dino.patch_size", d.patch_size, "aggregator.patch_size", a.patch_size);
  c.equal("dino.embed_dim", d.embed_dim, "aggregator.embed_dim", a.embed_dim);
  c.equal("dino.num_register_tokens", d.num_register_tokens, "aggregator.num_register_tokens", a.num_register_tokens);
  c.depth("dino.depth", d.depth);
  c.ratio("dino.mlp_ratio", d.mlp_ratio);
  c.divisible("dino.embed_dim", d.embed_dim, "dino.num_heads", d.num_heads);
  c.one_of("dino.ffn_layer", d.ffn_layer, {"mlp"});
  if (d.num_register_tokens < 0) c.fail("dino.num_register_tokens", "must not be negative");
  if (d.block_chunks != 0) c.fail("dino.block_chunks", "only 0 (flat blocks.N) is supported");

  c.one_of("aggregator.patch_embed", a.patch_embed,
           {"dinov2_vitl14_reg", "dinov2_vitb14_reg", "dinov2_vits14_reg", "dinov2_vitg2_reg"});
  c.one_of("aggregator.block_fn", a.block_fn, {"Block"});
  c.depth("aggregator.depth", a.depth);
  c.ratio("aggregator.mlp_ratio", a.mlp_ratio);
  c.divisible("aggregator.embed_dim", a.embed_dim, "aggregator.num_heads", a.num_heads);
  c.positive("aggregator.aa_block_size", a.aa_block_size);
  if (a.depth % a.aa_block_size != 0)
    c.fail("aggregator.depth", std::to_string(a.depth) + " is not a multiple of aggregator.aa_block_size");
  // The output list concatenates a frame and a global intermediate: both kinds are needed.
  const bool order_ok = a.aa_order.size() == 2 && a.aa_order[0] != a.aa_order[1] &&
                        std::all_of(a.aa_order.begin(), a.aa_order.end(),
                                    [](const std::string& t) { return t == "frame" || t == "global"; });
  if (!order_ok) c.fail("aggregator.aa_order", "must be [\"frame\", \"global\"] or [\"global\", \"frame\"]");

  if (cfg.enable_camera) {
    const auto& h = cfg.camera_head;
    c.equal("camera_head.dim_in", h.dim_in, "2 * aggregator.embed_dim", 2 * a.embed_dim);
    c.divisible("camera_head.dim_in", h.dim_in, "camera_head.num_heads", h.num_heads);
    c.depth("camera_head.trunk_depth", h.trunk_depth);
    c.ratio("camera_head.mlp_ratio", h.mlp_ratio);
    c.positive("camera_head.num_iterations", h.num_iterations);
    c.one_of("camera_head.pose_encoding_type", h.pose_encoding_type, {"absT_quaR_FoV"});
    // vggt/heads/head_act.py base_pose_act
    c.one_of("camera_head.trans_act", h.trans_act, {"linear", "inv_log", "exp", "relu"});
    c.one_of("camera_head.quat_act", h.quat_act, {"linear", "inv_log", "exp", "relu"});
    c.one_of("camera_head.fl_act", h.fl_act, {"linear", "inv_log", "exp", "relu"});
  }
  if (cfg.enable_depth) {
    check_dpt(c, "depth_head", cfg.depth_head, cfg);
    c.equal("depth_head.output_dim", cfg.depth_head.output_dim, "VGGT's depth head (depth + confidence)", 2);
    if (cfg.depth_head.feature_only) c.fail("depth_head.feature_only", "must be false");
  }
  if (cfg.enable_point) {
    check_dpt(c, "point_head", cfg.point_head, cfg);
    c.equal("point_head.output_dim", cfg.point_head.output_dim, "VGGT's point head (xyz + confidence)", 4);
    if (cfg.point_head.feature_only) c.fail("point_head.feature_only", "must be false");
  }
  if (cfg.enable_track) {
    const auto& t = cfg.track_head;
    const auto& f = cfg.track_feature_extractor;
    const auto& r = cfg.tracker;
    c.equal("track_head.dim_in", t.dim_in, "2 * aggregator.embed_dim", 2 * a.embed_dim);
    c.equal("track_head.patch_size", t.patch_size, "vggt.patch_size", cfg.patch_size);
    c.positive("track_head.iters", t.iters);
    check_dpt(c, "track_feature_extractor", f, cfg);
    if (!f.feature_only) c.fail("track_feature_extractor.feature_only", "must be true (TrackHead builds it so)");
    // TrackHead passes these to its feature extractor and tracker.
    c.equal("track_feature_extractor.features", f.features, "track_head.features", t.features);
    c.equal("tracker.latent_dim", r.latent_dim, "track_head.features", t.features);
    c.equal("tracker.stride", r.stride, "track_head.stride", t.stride);
    c.equal("tracker.corr_levels", r.corr_levels, "track_head.corr_levels", t.corr_levels);
    c.equal("tracker.corr_radius", r.corr_radius, "track_head.corr_radius", t.corr_radius);
    c.equal("tracker.hidden_size", r.hidden_size, "track_head.hidden_size", t.hidden_size);
    if (r.predict_conf != t.predict_conf) c.fail("tracker.predict_conf", "differs from track_head.predict_conf");
    c.depth("tracker.depth", r.depth);
    c.ratio("tracker.fixed_by_reference_code.mlp_ratio", r.updateformer_mlp_ratio);
    c.positive("tracker.corr_levels", r.corr_levels);
    c.positive("tracker.corr_radius", r.corr_radius);
    c.positive("tracker.num_virtual_tracks", r.num_virtual_tracks);
    c.divisible("tracker.hidden_size", r.hidden_size, "tracker.updateformer_num_heads", r.updateformer_num_heads);
  }
}

}  // namespace vge::model
