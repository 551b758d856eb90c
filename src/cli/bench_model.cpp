// `vggt-edge bench model --weights W [--config C] --frames S --size WxH [--heads ...] [--json]`:
// the whole forward pass on random images: wall time per module (patch_embed,
// aggregator, each head), peak device memory and peak host RSS.
// `--memory-only` records everything and executes nothing (peak device memory in seconds); without
// --weights it records the config's shapes alone (`--scheme`, model/shapes_only_checkpoint.h), and
// `--sweep-frames 1,2,4,...` prints peak memory against S (a table, `--plot` a PNG).
#include <sys/resource.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/bench_util.h"
#include "cli/commands.h"
#include "io/safetensors.h"
#include "model/checkpoint_spec.h"
#include "model/checkpoint_validate.h"
#include "model/config.h"
#include "model/residency.h"
#include "model/residency_json.h"
#include "pipeline/first_run_shaders.h"
#include "model/shapes_only_checkpoint.h"
#include "eval/plots.h"
#include "model/vggt.h"
#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge::cli {

namespace {

struct ModelArgs {
  std::string weights, config, size = "518x392", heads = "camera,depth,point", residency = "auto", scheme = "int8";
  std::string plot;
  std::vector<int64_t> sweep_frames;
  int64_t frames = 1, queries = 256;
  bool json = false, overwrite = false;
  bool memory_only = false;
};

struct ModelRun {
  nlohmann::json json;
  model::ResidencyDecision residency;
  std::vector<std::pair<std::string, double>> stages;
  DType layer_storage = DType::F32;
  double seconds = 0;
  uint64_t peak = 0, peak_reserved = 0;
  bool streamed = false;
};

std::shared_ptr<const io::SafetensorsFile> open_weights(const ModelArgs& a, const model::VggtConfig& cfg,
                                                        const model::HeadSet& heads) {
  if (a.weights.empty()) return model::shapes_only_checkpoint(cfg, a.scheme);
  auto file = std::make_shared<io::SafetensorsFile>(a.weights);
  model::require_valid_checkpoint(*file, model::checkpoint_spec(cfg), heads);
  return file;
}

ModelRun run_model(Context& ctx, const ModelArgs& a, const model::VggtConfig& cfg, const model::HeadSet& heads,
                   const std::shared_ptr<const io::SafetensorsFile>& file, int64_t frames, int64_t W, int64_t H) {
  model::Weights weights(ctx, file);
  // Before the images are allocated: the dry run counts its own.
  const model::ResidencyDecision residency =
      model::apply_residency(a.residency, weights, cfg, heads, frames, H, W, a.queries);
  if (!a.json && isatty(fileno(stderr))) std::fprintf(stderr, "weights %s\n", residency.reason.c_str());
  // Memory-only runs read nothing: the images need no values.
  Tensor images = a.memory_only ? Tensor(ctx, {frames, 3, H, W}, DType::F32, "images") : [&] {
    auto img = random_floats(size_t(frames * 3 * H * W), 5, 0.f, 1.f);
    return Tensor::from_host(ctx, {frames, 3, H, W}, img.data(), "images");
  }();
  model::Vggt vggt(weights, cfg, heads);
  const model::QueryPoints queries = model::grid_query_points(a.queries, W, H);
  Recorder rec(ctx);
  rec.set_memory_only(a.memory_only);
  const bool tty = !a.json && isatty(fileno(stderr));
  model::Progress progress = [&](const std::string& stage, int64_t done, int64_t total) {
    if (tty) std::fprintf(stderr, "\r  %-12s %lld/%lld   ", stage.c_str(), (long long)done, (long long)total);
    if (tty && done == total) std::fprintf(stderr, "\n");
  };
  ctx.allocator().reset_peak();
  const auto t0 = std::chrono::steady_clock::now();
  const auto out = vggt.forward(rec, images, nullptr, progress, &queries);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& mem = ctx.allocator().stats();
  ModelRun r;
  r.residency = residency;
  r.stages.assign(out.stage_seconds.begin(), out.stage_seconds.end());
  r.seconds = total;
  r.peak = mem.peak_in_use;
  r.peak_reserved = mem.peak_reserved;
  r.streamed = weights.streaming();
  r.layer_storage = out.layer_storage;
  nlohmann::json stages = nlohmann::json::object();
  for (auto& [name, sec] : out.stage_seconds) stages[name] = sec;
  r.json = {{"op", "model"}, {"config", cfg.name}, {"weights", a.weights.empty() ? file->path().string() : a.weights},
            {"frames", frames}, {"width", W}, {"height", H}, {"heads", heads.to_string()}, {"device", ctx.caps().name},
            {"weights_streamed", r.streamed}, {"residency", model::residency_json(a.residency, residency)},
            {"layer_storage", dtype_name(out.layer_storage)}, {"memory_only", a.memory_only}, {"seconds", total}, {"stages", stages}, {"peak_device_bytes", r.peak},
            {"peak_device_reserved_bytes", r.peak_reserved}};
  return r;
}

double peak_rss_gib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) * 1024.0 / double(1ull << 30);
}

// Peak device memory against S: one memory-only recording per frame count, a table (and a plot).
void sweep_frames(const ModelArgs& a, const model::VggtConfig& cfg, const model::HeadSet& heads, int64_t W, int64_t H) {
  auto file = open_weights(a, cfg, heads);
  Context ctx;
  nlohmann::json rows = nlohmann::json::array();
  eval::StrategyCurve curve{"peak device memory", {}, {}, {}};
  if (!a.json)
    std::printf("model %s, %s weights, %lldx%lld, heads %s, on %s — memory only (nothing executed)\n"
                "  %6s  %14s  %14s  %-9s %s\n",
                cfg.name.c_str(), a.weights.empty() ? a.scheme.c_str() : a.weights.c_str(), (long long)W, (long long)H,
                heads.to_string().c_str(), ctx.caps().name.c_str(), "S", "peak in use", "peak reserved", "weights",
                "layers kept as");
  for (int64_t S : a.sweep_frames) {
    std::string error;
    ModelRun r;
    try {
      r = run_model(ctx, a, cfg, heads, file, S, W, H);
    } catch (const OutOfDeviceMemory& e) {
      error = e.what();
    }
    if (!error.empty()) {
      rows.push_back({{"frames", S}, {"error", error}});
      if (!a.json) std::printf("  %6lld  out of device memory: %s\n", (long long)S, error.c_str());
      continue;
    }
    rows.push_back(r.json);
    curve.frames.push_back(double(S));
    curve.mean.push_back(double(r.peak) / double(1ull << 30));
    if (!a.json)
      std::printf("  %6lld  %14s  %14s  %-9s %s\n", (long long)S, format_bytes(r.peak).c_str(),
                  format_bytes(r.peak_reserved).c_str(), r.streamed ? "streamed" : "resident", dtype_name(r.layer_storage));
  }
  if (!a.plot.empty() && !curve.frames.empty())
    eval::plot_metric_vs_frames(a.plot, {curve},
                                cfg.name + " peak device memory, " + std::to_string(W) + "x" + std::to_string(H) + ", " +
                                    heads.to_string(),
                                "GiB", a.overwrite);
  if (a.json) std::cout << nlohmann::json{{"op", "model_memory_sweep"}, {"runs", rows}}.dump(2) << "\n";
}

void bench_model(const ModelArgs& a) {
  int64_t W = 0, H = 0;
  if (std::sscanf(a.size.c_str(), "%ldx%ld", &W, &H) != 2 || W <= 0 || H <= 0 || W % 14 || H % 14)
    throw CLI::ValidationError("--size", a.size + ": expected WxH, multiples of 14 (e.g. 518x392)");
  if (a.weights.empty() && !a.memory_only)
    throw CLI::RequiredError("--weights (only --memory-only runs without a checkpoint)");
  if (!a.sweep_frames.empty() && !a.memory_only) throw CLI::ValidationError("--sweep-frames", "needs --memory-only");
  const model::VggtConfig cfg = a.config.empty() ? model::vggt_1b_config() : model::load_config(a.config);
  const model::HeadSet heads = model::parse_heads(a.heads);
  if (!a.sweep_frames.empty()) return sweep_frames(a, cfg, heads, W, H);
  auto file = open_weights(a, cfg, heads);
  Context ctx;
  // A forward that meets pipelines this machine has not run compiles them inside the timed run
  // (seconds each on lavapipe): counted, said, and in --json, so a cold figure is not taken for a warm one.
  pipeline::FirstRunShaders first_run(ctx);
  const ModelRun r = run_model(ctx, a, cfg, heads, file, a.frames, W, H);
  nlohmann::json j = r.json;
  j["peak_host_rss_bytes"] = uint64_t(peak_rss_gib() * double(1ull << 30));
  j["shaders"] = first_run.report();
  if (!a.memory_only) first_run.save();  // a memory-only run dispatches nothing: nothing was compiled
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("model %s: S=%lld %lldx%lld, heads %s, on %s (weights %s)%s\n", cfg.name.c_str(), (long long)a.frames,
              (long long)W, (long long)H, heads.to_string().c_str(), ctx.caps().name.c_str(),
              r.streamed ? "streamed per module" : "resident",
              a.memory_only ? " — memory only: nothing executed, the times are not the model's" : "");
  if (a.weights.empty()) std::printf("  weights: %s\n", file->path().c_str());
  std::printf("  weights %s\n", r.residency.reason.c_str());
  std::printf("  aggregator layers kept for the heads in %s\n", dtype_name(r.layer_storage));
  for (auto& [name, sec] : r.stages) std::printf("  %-12s %8.2f s\n", name.c_str(), sec);
  std::printf("  %-12s %8.2f s\n", "total", r.seconds);
  std::printf("  peak device memory %s (reserved %s), peak host RSS %.2f GiB\n", format_bytes(r.peak).c_str(),
              format_bytes(r.peak_reserved).c_str(), peak_rss_gib());
  if (!a.memory_only && first_run.new_kernels() > 0)
    std::printf("  first run on this machine: %d shaders were compiled inside the timed forward (run again for a warm "
                "figure)\n",
                first_run.new_kernels());
}

}  // namespace

void add_bench_model(CLI::App* bench) {
  auto a = std::make_shared<ModelArgs>();
  auto* cmd = bench->add_subcommand("model", "the whole VGGT forward pass: time per module and peak memory");
  cmd->add_option("--weights", a->weights,
                  "checkpoint (.safetensors); with --memory-only it may be left out: the config's shapes are recorded");
  cmd->add_option("--scheme", a->scheme, "without --weights: the weights' format fp32 | fp16 | int8 | int8g | int4 (default int8)")
      ->check(CLI::IsMember({"fp32", "fp16", "int8", "int8g", "int4"}));
  cmd->add_option("--sweep-frames", a->sweep_frames, "with --memory-only: peak device memory for each S of this list")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--plot", a->plot, "with --sweep-frames: write peak memory vs S as this PNG");
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing --plot file");
  cmd->add_option("--config", a->config, "config.json (default VGGT-1B)");
  cmd->add_option("--frames", a->frames, "frames S")->check(CLI::PositiveNumber);
  cmd->add_option("--size", a->size, "WxH, multiples of 14 (default 518x392)");
  cmd->add_option("--heads", a->heads, "heads to run (default camera,depth,point)");
  cmd->add_option("--queries", a->queries, "track head: query points, on a grid over frame 0 (default 256)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--weights-residency", a->residency, "auto | stream | resident");
  cmd->add_flag("--memory-only", a->memory_only,
                "allocate and record everything as a real run, execute nothing: peak device memory in seconds "
                "(times and outputs are meaningless)");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_model(*a); });
}

}  // namespace vge::cli
