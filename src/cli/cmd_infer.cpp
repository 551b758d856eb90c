// `vggt-edge infer --weights W [--config C] --inputs I --out O [--heads ...]`: raw
// tensors in and out under the golden fixtures' names, so anyone can compare the
// engine with the official PyTorch code on any input.
//   in:  images [S, 3, H, W] float in [0, 1]; track head: query_points [N, 2] (x, y pixels in
//        frame 0) from the inputs file, or --query-points FILE (text, one "x y" per line)
//   out: pose_enc [1, S, 9], pose_enc_list [iters, 1, S, 9], depth [1, S, H, W, 1],
//        depth_conf [1, S, H, W], world_points [1, S, H, W, 3], world_points_conf [1, S, H, W],
//        track [1, S, N, 2], track_list [iters, 1, S, N, 2], vis [1, S, N], conf [1, S, N]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "io/output_rule.h"
#include "io/safetensors.h"
#include "io/safetensors_writer.h"
#include "model/checkpoint_spec.h"
#include "model/checkpoint_validate.h"
#include "model/config.h"
#include "model/vggt.h"
#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge::cli {

namespace {

struct InferArgs {
  std::string weights, config, inputs, out, heads = "camera,depth,point", query_points;
  bool overwrite = false, json = false, quiet = false;
};

// Track queries: --query-points FILE (one "x y" per line, '#' comments) or the inputs' query_points.
model::QueryPoints read_query_points(const InferArgs& a, const io::SafetensorsFile& inputs) {
  model::QueryPoints q;
  if (!a.query_points.empty()) {
    std::ifstream in(a.query_points);
    if (!in) throw Error(a.query_points + ": cannot open");
    std::string line;
    for (int64_t n = 1; std::getline(in, line); ++n) {
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
      float x = 0, y = 0;
      char extra = 0;
      if (std::sscanf(line.c_str(), "%f %f %c", &x, &y, &extra) != 2)
        throw Error(a.query_points + ":" + std::to_string(n) + ": expected \"x y\" (two numbers), got \"" + line + "\"");
      q.xy.push_back(x);
      q.xy.push_back(y);
    }
    q.shape = {int64_t(q.xy.size() / 2), 2};
  } else if (inputs.contains("query_points")) {
    q.shape = inputs.info("query_points").shape;
    q.xy = inputs.to_f32("query_points");
  } else {
    throw UsageError("--heads track needs query points: a query_points [N, 2] tensor in " + a.inputs +
                " or --query-points FILE (one \"x y\" pixel pair per line)");
  }
  model::check_query_points(q.shape, q.xy);
  return q;
}

void infer(const InferArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  model::VggtConfig cfg = a.config.empty() ? model::vggt_1b_config() : model::load_config(a.config);
  model::HeadSet heads = model::parse_heads(a.heads);
  auto weights_file = std::make_shared<io::SafetensorsFile>(a.weights);
  io::SafetensorsFile inputs(a.inputs);
  // As the official model does: query points given (--query-points or the inputs' query_points)
  // mean the track head runs, whatever --heads says (said on a terminal; quiet otherwise).
  if (!heads.track && (!a.query_points.empty() || inputs.contains("query_points"))) {
    heads.track = true;
    if (!a.quiet && !a.json && isatty(fileno(stderr)))
      std::fprintf(stderr, "vggt-edge: note: query points given: the track head runs too\n");
  }
  // Every missing, unexpected or mis-shaped tensor is reported at once, before any work.
  model::require_valid_checkpoint(*weights_file, model::checkpoint_spec(cfg), heads);
  if (!inputs.contains("images")) throw Error(a.inputs + ": no tensor 'images' ([S, 3, H, W] float in [0, 1])");
  const Shape ishape = inputs.info("images").shape;
  if (ishape.size() != 4 || ishape[1] != 3)
    throw Error(a.inputs + ": images: got " + shape_string(ishape) + ", expected [S, 3, H, W]");
  const model::QueryPoints queries = heads.track ? read_query_points(a, inputs) : model::QueryPoints{};
  for (const auto& in : {a.weights, a.config, a.inputs, a.query_points}) io::note_input(in);
  io::check_output(a.out, a.overwrite, "--out");  // before the forward: a refused path fails at once

  Context ctx;
  model::Weights weights(ctx, weights_file);
  const auto images_host = inputs.to_f32("images");
  Tensor images = Tensor::from_host(ctx, ishape, images_host.data(), "images");
  model::Vggt vggt(weights, cfg, heads);
  Recorder rec(ctx);
  const bool tty = !a.quiet && !a.json && isatty(fileno(stderr));
  model::Progress progress = [&](const std::string& stage, int64_t done, int64_t total) {
    if (tty) std::fprintf(stderr, "\r%-12s %lld/%lld", stage.c_str(), (long long)done, (long long)total);
    if (tty && done == total) std::fprintf(stderr, "\n");
  };
  ctx.allocator().reset_peak();
  const model::VggtOutputs o = vggt.forward(rec, images, nullptr, progress, heads.track ? &queries : nullptr);
  const int64_t S = o.S, H = o.H, W = o.W;

  std::vector<io::TensorDecl> decls;
  std::vector<std::pair<std::string, const std::vector<float>*>> data;
  std::vector<float> list;
  if (heads.camera) {
    for (auto& it : o.pose_enc_list) list.insert(list.end(), it.begin(), it.end());
    decls.push_back({"pose_enc", DType::F32, {1, S, 9}});
    data.emplace_back("pose_enc", &o.pose_enc);
    decls.push_back({"pose_enc_list", DType::F32, {int64_t(o.pose_enc_list.size()), 1, S, 9}});
    data.emplace_back("pose_enc_list", &list);
  }
  if (heads.depth) {
    decls.push_back({"depth", DType::F32, {1, S, H, W, 1}});
    data.emplace_back("depth", &o.depth);
    decls.push_back({"depth_conf", DType::F32, {1, S, H, W}});
    data.emplace_back("depth_conf", &o.depth_conf);
  }
  if (heads.point) {
    decls.push_back({"world_points", DType::F32, {1, S, H, W, 3}});
    data.emplace_back("world_points", &o.world_points);
    decls.push_back({"world_points_conf", DType::F32, {1, S, H, W}});
    data.emplace_back("world_points_conf", &o.world_points_conf);
  }
  std::vector<float> track_list;
  if (heads.track) {
    const int64_t N = o.N;
    for (auto& it : o.track_list) track_list.insert(track_list.end(), it.begin(), it.end());
    decls.push_back({"track", DType::F32, {1, S, N, 2}});
    data.emplace_back("track", &o.track);
    decls.push_back({"track_list", DType::F32, {int64_t(o.track_list.size()), 1, S, N, 2}});
    data.emplace_back("track_list", &track_list);
    decls.push_back({"vis", DType::F32, {1, S, N}});
    data.emplace_back("vis", &o.vis);
    if (!o.conf.empty()) {
      decls.push_back({"conf", DType::F32, {1, S, N}});
      data.emplace_back("conf", &o.conf);
    }
  }
  io::SafetensorsWriter writer(a.out, decls, {{"producer", "vggt-edge infer"}, {"heads", heads.to_string()}},
                               a.overwrite);
  for (auto& [name, values] : data) writer.write_f32(name, *values);
  writer.commit();

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json)
    std::cout << nlohmann::json{{"out", a.out}, {"frames", S}, {"height", H}, {"width", W}, {"heads", heads.to_string()},
                                {"device", ctx.caps().name}, {"seconds", secs},
                                {"peak_device_bytes", ctx.allocator().stats().peak_in_use},
                                {"peak_device_reserved_bytes", ctx.allocator().stats().peak_reserved},
                                {"weights_streamed", weights.streaming()}}
                     .dump(2)
              << "\n";
  else if (!a.quiet && tty)
    std::fprintf(stderr, "wrote %s (%lld frames %lldx%lld, %.1f s)\n", a.out.c_str(), (long long)S, (long long)W,
                 (long long)H, secs);
}

}  // namespace

void add_infer_command(CLI::App& app) {
  auto a = std::make_shared<InferArgs>();
  auto* cmd = app.add_subcommand("infer", "Run VGGT on raw tensors (fixture format) and write raw outputs");
  cmd->add_option("--weights", a->weights, "checkpoint (.safetensors, official tensor names)")->required();
  cmd->add_option("--config", a->config, "model config.json (golden-fixture format); default VGGT-1B");
  cmd->add_option("--inputs", a->inputs, "safetensors with images [S, 3, H, W] in [0, 1]")->required();
  cmd->add_option("--out", a->out, "output .safetensors")->required();
  cmd->add_option("--heads", a->heads, "comma list of camera, depth, point, track");
  cmd->add_option("--query-points", a->query_points,
                  "track queries: text file, one \"x y\" pixel pair (frame 0) per line; default: the inputs' query_points");
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing output file (never an input)");
  cmd->add_flag("--json", a->json, "print a machine-readable summary");
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->callback([a] { infer(*a); });
}

}  // namespace vge::cli
