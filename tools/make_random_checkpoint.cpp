// make_random_checkpoint: a VGGT checkpoint with the official tensor names and
// shapes (model/checkpoint_spec.h) and random values, for benchmarks and memory
// tests without the real weights. Default: VGGT-1B (1797 tensors, 5.0 GB in fp32).
//
//   make_random_checkpoint --out W.safetensors [--config C.json] [--dtype f32|f16|bf16]
//                          [--seed N] [--heads camera,depth,point,track] [--force] [--piece N]
//
// Streaming: the header is written first, then one tensor after another in pieces
// of 1M values, so memory stays at a few MB whatever the model size.
//
// Initialisation, chosen so that a forward pass stays finite and O(1) (it is not the
// official training init; values are deterministic per (seed, tensor name), so a
// tensor does not change when other heads are left out):
//   Linear / Conv2d weights   normal(0, s), s = min(0.02, 1/sqrt(fan_in)), fan_in = in * kh * kw:
//                             no layer amplifies its input's variance, deep stacks stay bounded
//   ConvTranspose2d weights   same with fan_in = in (stride = kernel: one tap per output)
//   biases                    normal(0, 0.02)
//   LayerNorm / GroupNorm     weight 1, bias 0
//   LayerScale gamma          the config's init_values (official LayerScale init):
//                             DINO 1.0, aggregator and camera trunk 0.01
//   tokens, pos_embed         normal(0, 0.02); mask_token and empty_pose_tokens 0 (official zeros)
//   camera_head.pose_branch.fc2.bias[7:9] (FoV) += 0.35, as the golden fixtures do: FoV goes
//                             through relu, and FoV <= 0 would make the intrinsics infinite
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "cli/stop_signals.h"
#include "io/output_rule.h"
#include "io/safetensors_writer.h"
#include "model/checkpoint_spec.h"

namespace {

using namespace vge;

// Counter-based generator: value i of a tensor depends only on (key, i), so pieces
// can be generated in any size and order.
uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t tensor_key(uint64_t seed, const std::string& name) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a of the name
  for (unsigned char c : name) h = (h ^ c) * 0x100000001b3ull;
  return splitmix64(seed ^ h);
}

// Normals for elements [first, first + out.size()): element i is the cos (even i) or
// sin (odd i) half of the Box-Muller pair drawn from counter i / 2, so the values do
// not depend on how a tensor is cut into pieces.
void fill_normal(uint64_t key, uint64_t first, std::span<float> out, float mean, float stddev) {
  auto pair = [&](uint64_t j, double& c, double& s) {
    const uint64_t bits = splitmix64(key + j);
    const double u1 = (double(bits >> 40) + 1.0) / 16777217.0;  // (0, 1]: log is finite
    const double u2 = double(bits & 0xffffff) / 16777216.0;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    c = r * std::cos(angle);
    s = r * std::sin(angle);
  };
  double c, s;
  size_t k = 0;
  for (; k < out.size(); ++k) {
    const uint64_t i = first + k;
    if ((i & 1) == 0 && k + 1 < out.size()) {  // a whole pair: one log/sqrt/sincos for two values
      pair(i >> 1, c, s);
      out[k] = mean + stddev * float(c);
      out[++k] = mean + stddev * float(s);
    } else {
      pair(i >> 1, c, s);
      out[k] = mean + stddev * float((i & 1) ? s : c);
    }
  }
}

// LayerScale gamma: the init_values of the module tree the tensor belongs to.
double layer_scale_init(const model::VggtConfig& cfg, const std::string& name) {
  const auto v = name.starts_with("aggregator.patch_embed.") ? cfg.dino.init_values
                 : name.starts_with("aggregator.")           ? cfg.aggregator.init_values
                                                              : cfg.camera_head.init_values;
  return v.value_or(1.0);
}

struct Init {
  bool constant;
  float mean, stddev;
};

Init init_for(const model::VggtConfig& cfg, const model::TensorSpec& t) {
  using K = model::ParamKind;
  switch (t.kind) {
    case K::Weight:
    case K::TransposedConv: {
      int64_t fan_in = 1;
      if (t.kind == K::TransposedConv) {
        fan_in = t.shape[0];
      } else {
        for (size_t d = 1; d < t.shape.size(); ++d) fan_in *= t.shape[d];
      }
      return {false, 0.f, float(std::min(0.02, 1.0 / std::sqrt(double(std::max<int64_t>(fan_in, 1)))))};
    }
    case K::Bias: return {false, 0.f, 0.02f};
    case K::NormWeight: return {true, 1.f, 0.f};
    case K::NormBias: return {true, 0.f, 0.f};
    case K::LayerScale: return {true, float(layer_scale_init(cfg, t.name)), 0.f};
    case K::Token:
      if (t.name.ends_with(".mask_token") || t.name.ends_with(".empty_pose_tokens")) return {true, 0.f, 0.f};
      return {false, 0.f, 0.02f};
  }
  return {true, 0.f, 0.f};
}

int run(int argc, char** argv) {
  CLI::App app{"Write a random VGGT checkpoint with the official tensor names and shapes"};
  std::string out, config_path, dtype_arg = "f32", heads_arg;
  uint64_t seed = 0;
  bool overwrite = false;
  size_t piece_values = size_t(1) << 20;  // 4 MB of floats per write
  app.add_option("--out", out, "output .safetensors file")->required();
  app.add_option("--config", config_path, "config.json in the golden-fixture format (default: VGGT-1B)");
  app.add_option("--dtype", dtype_arg, "stored element type")->check(CLI::IsMember({"f32", "f16", "bf16"}));
  app.add_option("--seed", seed, "random seed (values are a function of seed and tensor name)");
  app.add_option("--heads", heads_arg, "heads to include, e.g. camera,depth (default: all the config enables)");
  app.add_flag("--overwrite,--force", overwrite, "replace an existing file (--force: the old spelling)");
  app.add_option("--piece", piece_values, "values generated per write (memory bound; the output does not depend on it)")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--force")
      std::fprintf(stderr, "make_random_checkpoint: warning: --force is now --overwrite (the old spelling goes in the next release)\n");

  io::note_input(config_path);  // never written over, even with --overwrite
  const model::VggtConfig cfg = config_path.empty() ? model::vggt_1b_config() : model::load_config(config_path);
  const model::CheckpointSpec spec = model::checkpoint_spec(cfg);
  const model::HeadSet heads = heads_arg.empty() ? spec.heads : model::parse_heads(heads_arg);
  if (!spec.heads.contains(heads))
    throw UsageError("--heads " + heads.to_string() + ": the config enables only " + spec.heads.to_string());
  const DType dtype = dtype_arg == "f16" ? DType::F16 : dtype_arg == "bf16" ? DType::BF16 : DType::F32;

  std::vector<const model::TensorSpec*> chosen;
  std::vector<io::TensorDecl> decls;
  int64_t params = 0;
  for (const auto& t : spec.tensors) {
    if (!model::part_requested(t.part, heads)) continue;
    chosen.push_back(&t);
    decls.push_back({t.name, dtype, t.shape});
    params += numel(t.shape);
  }
  const io::Metadata metadata = {
      {"generator", "vggt-edge tools/make_random_checkpoint"},
      {"random_weights", "true"},  // never to be mistaken for trained weights
      {"config", cfg.name},
      {"heads", heads.to_string()},
      {"seed", std::to_string(seed)},
  };

  const auto start = std::chrono::steady_clock::now();
  io::SafetensorsWriter writer(out, decls, metadata, overwrite);
  std::vector<float> piece;
  for (const model::TensorSpec* t : chosen) {
    const Init init = init_for(cfg, *t);
    const uint64_t key = tensor_key(seed, t->name);
    const uint64_t n = uint64_t(numel(t->shape));
    const bool fov_bias = t->name == "camera_head.pose_branch.fc2.bias";
    for (uint64_t first = 0; first < n; first += piece_values) {
      piece.resize(size_t(std::min<uint64_t>(piece_values, n - first)));
      if (init.constant) std::fill(piece.begin(), piece.end(), init.mean);
      else fill_normal(key, first, piece, init.mean, init.stddev);
      if (fov_bias)
        for (uint64_t i = 7; i < 9; ++i)
          if (i >= first && i < first + piece.size()) piece[i - first] += 0.35f;
      writer.write_f32(t->name, piece);
    }
    throw_if_stopped("writing " + t->name);
  }
  writer.commit();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s: %zu tensors, %lld parameters, %s, %.2f GB, config %s, heads %s, seed %llu, %.1f s\n", out.c_str(),
              decls.size(), static_cast<long long>(params), dtype_name(dtype), double(writer.file_bytes()) / 1e9,
              cfg.name.c_str(), heads.to_string().c_str(), static_cast<unsigned long long>(seed), seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  vge::cli::install_stop_signals("make_random_checkpoint");
  try {
    return run(argc, argv);
  } catch (const vge::Interrupted& e) {
    std::fprintf(stderr, "%s\n", vge::cli::interrupted_message("make_random_checkpoint", e).c_str());
    return vge::cli::exit_code_for(e);
  } catch (const vge::UsageError& e) {
    std::fprintf(stderr, "make_random_checkpoint: error: %s\n", e.what());
    return 2;
  } catch (const vge::Error& e) {
    std::fprintf(stderr, "make_random_checkpoint: error: %s\n", e.what());
    return 1;
  }
}
