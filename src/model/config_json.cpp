// config.json (golden-fixture format) -> VggtConfig. Each section is read by a
// Section that knows its dotted name, so every error says which key is wrong.
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "model/config.h"

namespace vge::model {

namespace {

using nlohmann::json;

// Every integer of the format is a size, count or index of a model that fits in memory (VGGT-1B's
// largest is 2048). Bounding them where they are read keeps the arithmetic on them here, in
// validate_config and in checkpoint_spec (3 * latent_dim, img_size / patch_size, ...) far from
// int64 overflow, whatever a file holds.
constexpr int64_t kMaxConfigInteger = int64_t(1) << 16;

bool in_config_range(const json& v) {
  if (v.is_number_unsigned()) return v.get<uint64_t>() <= uint64_t(kMaxConfigInteger);
  const int64_t x = v.get<int64_t>();
  return x >= -kMaxConfigInteger && x <= kMaxConfigInteger;
}

class Section {
 public:
  // `obj` may be null (section absent: every get() keeps the default).
  Section(const json* obj, std::string name, std::string_view source)
      : obj_(obj), name_(std::move(name)), source_(source) {
    if (obj_ && !obj_->is_object()) fail("", "must be a JSON object, got " + std::string(obj_->type_name()));
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(std::string(source_) + ": " + name_ + (key.empty() ? "" : "." + key) + ": " + what);
  }

  const json* find(const char* key) {
    if (!obj_) return nullptr;
    const auto it = obj_->find(key);
    if (it == obj_->end()) return nullptr;
    used_.insert(key);
    return &*it;
  }

  template <class T>
  void get(const char* key, T& out) {
    const json* v = find(key);
    if (!v) return;
    auto wrong = [&](const char* want) { fail(key, std::string("expected ") + want + ", got " + v->dump()); };
    auto out_of_range = [&](const json& e) {
      fail(key, e.dump() + " is out of range (integers here are at most " + std::to_string(kMaxConfigInteger) +
                    " in magnitude)");
    };
    if constexpr (std::is_same_v<T, bool>) {
      if (!v->is_boolean()) wrong("true or false");
      out = v->get<bool>();
    } else if constexpr (std::is_same_v<T, int64_t>) {
      if (!v->is_number_integer()) wrong("an integer");
      if (!in_config_range(*v)) out_of_range(*v);
      out = v->get<int64_t>();
    } else if constexpr (std::is_same_v<T, double>) {
      if (!v->is_number()) wrong("a number");
      out = v->get<double>();
    } else if constexpr (std::is_same_v<T, std::optional<double>>) {
      if (v->is_null()) out.reset();
      else if (v->is_number()) out = v->get<double>();
      else wrong("a number or null");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!v->is_string()) wrong("a string");
      out = v->get<std::string>();
    } else if constexpr (std::is_same_v<T, std::vector<int64_t>>) {
      if (!v->is_array()) wrong("an array of integers");
      out.clear();
      for (const auto& e : *v) {
        if (!e.is_number_integer()) wrong("an array of integers");
        if (!in_config_range(e)) out_of_range(e);
        out.push_back(e.get<int64_t>());
      }
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (!v->is_array()) wrong("an array of strings");
      out.clear();
      for (const auto& e : *v) {
        if (!e.is_string()) wrong("an array of strings");
        out.push_back(e.get<std::string>());
      }
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

  // A nested object, read as its own section.
  Section sub(const char* key) { return Section(find(key), name_ + "." + key, source_); }

  // Keys nobody asked for are typos or options this engine does not know: refuse them.
  void finish() const {
    if (!obj_) return;
    for (const auto& [k, v] : obj_->items())
      if (!used_.count(k)) fail(k, "unknown key (not an argument of the official module)");
  }

 private:
  const json* obj_;
  std::string name_;
  std::string_view source_;
  std::set<std::string> used_;
};

const json* section(const json& root, const char* name) {
  const auto it = root.find(name);
  return it == root.end() ? nullptr : &*it;
}

void read_vggt(Section s, VggtConfig& c) {
  s.get("img_size", c.img_size);
  s.get("patch_size", c.patch_size);
  s.get("embed_dim", c.embed_dim);
  s.get("enable_camera", c.enable_camera);
  s.get("enable_point", c.enable_point);
  s.get("enable_depth", c.enable_depth);
  s.get("enable_track", c.enable_track);
  s.finish();
}

void read_dino(Section s, DinoConfig& d) {
  s.get("arch", d.arch);
  s.get("img_size", d.img_size);
  s.get("patch_size", d.patch_size);
  s.get("embed_dim", d.embed_dim);
  s.get("depth", d.depth);
  s.get("num_heads", d.num_heads);
  s.get("mlp_ratio", d.mlp_ratio);
  s.get("num_register_tokens", d.num_register_tokens);
  s.get("block_fn", d.block_fn);
  s.get("ffn_layer", d.ffn_layer);
  s.get("qkv_bias", d.qkv_bias);
  s.get("proj_bias", d.proj_bias);
  s.get("ffn_bias", d.ffn_bias);
  s.get("qk_norm", d.qk_norm);
  s.get("init_values", d.init_values);
  s.get("interpolate_antialias", d.interpolate_antialias);
  s.get("interpolate_offset", d.interpolate_offset);
  s.get("block_chunks", d.block_chunks);
  s.get("layernorm_eps", d.layernorm_eps);
  // Recorded by the fixture, derived here: a disagreement means img_size/patch_size are off.
  std::vector<int64_t> grid;
  s.get("pos_embed_grid", grid);
  // A patch size <= 0 is validate_config's to report: no grid can be derived from it.
  if (!grid.empty() && d.patch_size > 0) {
    const auto want = d.pos_embed_grid();
    if (grid.size() != 2 || grid[0] != want[0] || grid[1] != want[1])
      s.fail("pos_embed_grid", "does not match img_size // patch_size = " + std::to_string(want[0]));
  }
  s.finish();
}

void read_aggregator(Section s, AggregatorConfig& a) {
  s.get("img_size", a.img_size);
  s.get("patch_size", a.patch_size);
  s.get("embed_dim", a.embed_dim);
  s.get("depth", a.depth);
  s.get("num_heads", a.num_heads);
  s.get("mlp_ratio", a.mlp_ratio);
  s.get("num_register_tokens", a.num_register_tokens);
  s.get("block_fn", a.block_fn);
  s.get("qkv_bias", a.qkv_bias);
  s.get("proj_bias", a.proj_bias);
  s.get("ffn_bias", a.ffn_bias);
  s.get("patch_embed", a.patch_embed);
  s.get("aa_order", a.aa_order);
  s.get("aa_block_size", a.aa_block_size);
  s.get("qk_norm", a.qk_norm);
  s.get("rope_freq", a.rope_freq);
  s.get("init_values", a.init_values);
  s.get("layernorm_eps", a.layernorm_eps);
  s.finish();
}

void read_camera(Section s, CameraHeadConfig& h) {
  s.get("dim_in", h.dim_in);
  s.get("trunk_depth", h.trunk_depth);
  s.get("pose_encoding_type", h.pose_encoding_type);
  s.get("num_heads", h.num_heads);
  s.get("mlp_ratio", h.mlp_ratio);
  s.get("init_values", h.init_values);
  s.get("trans_act", h.trans_act);
  s.get("quat_act", h.quat_act);
  s.get("fl_act", h.fl_act);
  s.get("num_iterations", h.num_iterations);
  s.finish();
}

void read_dpt(Section s, DptHeadConfig& d) {
  s.get("dim_in", d.dim_in);
  s.get("patch_size", d.patch_size);
  s.get("output_dim", d.output_dim);
  s.get("activation", d.activation);
  s.get("conf_activation", d.conf_activation);
  s.get("features", d.features);
  s.get("out_channels", d.out_channels);
  s.get("intermediate_layer_idx", d.intermediate_layer_idx);
  s.get("pos_embed", d.pos_embed);
  s.get("feature_only", d.feature_only);
  s.get("down_ratio", d.down_ratio);
  s.get("frames_chunk_size", d.frames_chunk_size);
  s.finish();
}

void read_track_head(Section s, TrackHeadConfig& t) {
  s.get("dim_in", t.dim_in);
  s.get("patch_size", t.patch_size);
  s.get("features", t.features);
  s.get("iters", t.iters);
  s.get("predict_conf", t.predict_conf);
  s.get("stride", t.stride);
  s.get("corr_levels", t.corr_levels);
  s.get("corr_radius", t.corr_radius);
  s.get("hidden_size", t.hidden_size);
  s.finish();
}

void read_tracker(Section s, TrackerConfig& r) {
  s.get("stride", r.stride);
  s.get("corr_levels", r.corr_levels);
  s.get("corr_radius", r.corr_radius);
  s.get("latent_dim", r.latent_dim);
  s.get("hidden_size", r.hidden_size);
  s.get("use_spaceatt", r.use_spaceatt);
  s.get("depth", r.depth);
  s.get("max_scale", r.max_scale);
  s.get("predict_conf", r.predict_conf);
  Section fixed = s.sub("fixed_by_reference_code");
  fixed.get("updateformer_num_heads", r.updateformer_num_heads);
  fixed.get("num_virtual_tracks", r.num_virtual_tracks);
  fixed.get("mlp_ratio", r.updateformer_mlp_ratio);
  // Derived from latent_dim in the reference code; recorded values must agree.
  int64_t transformer_dim = r.transformer_dim(), flow_head_out = r.flow_head_out();
  fixed.get("transformer_dim", transformer_dim);
  fixed.get("flow_head_out", flow_head_out);
  if (transformer_dim != r.transformer_dim())
    fixed.fail("transformer_dim", std::to_string(transformer_dim) + " != 3 * latent_dim + 4 = " +
                                      std::to_string(r.transformer_dim()));
  if (flow_head_out != r.flow_head_out())
    fixed.fail("flow_head_out", std::to_string(flow_head_out) + " != latent_dim + 2 = " + std::to_string(r.flow_head_out()));
  fixed.finish();
  s.finish();
}

}  // namespace

VggtConfig parse_config(std::string_view json_text, std::string_view source) {
  json root;
  try {
    root = json::parse(json_text.begin(), json_text.end());
  } catch (const json::exception& e) {
    throw ConfigError(std::string(source) + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) throw ConfigError(std::string(source) + ": must be a JSON object");

  VggtConfig c;
  if (const json* n = section(root, "name"); n && n->is_string()) c.name = n->get<std::string>();
  read_vggt(Section(section(root, "vggt"), "vggt", source), c);
  read_dino(Section(section(root, "dino"), "dino", source), c.dino);
  read_aggregator(Section(section(root, "aggregator"), "aggregator", source), c.aggregator);
  read_camera(Section(section(root, "camera_head"), "camera_head", source), c.camera_head);
  read_dpt(Section(section(root, "depth_head"), "depth_head", source), c.depth_head);
  read_dpt(Section(section(root, "point_head"), "point_head", source), c.point_head);
  read_track_head(Section(section(root, "track_head"), "track_head", source), c.track_head);
  read_dpt(Section(section(root, "track_feature_extractor"), "track_feature_extractor", source),
           c.track_feature_extractor);
  read_tracker(Section(section(root, "tracker"), "tracker", source), c.tracker);
  validate_config(c, source);
  return c;
}

VggtConfig load_config(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path.string() + ": read failed");
  return parse_config(text.str(), path.string());
}

}  // namespace vge::model
