// `vggt-edge bench model --weights W [--config C] --frames S --size WxH [--heads ...] [--json]`:
// the whole forward pass on random images: wall time per module (patch_embed,
// aggregator, each head), peak device memory and peak host RSS, next to the
// official PyTorch fp32 CPU figures of this machine class (MODEL_NOTES.md).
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
#include "model/vggt.h"
#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge::cli {

namespace {

struct ModelArgs {
  std::string weights, config, size = "518x392", heads = "camera,depth,point", residency = "auto";
  int64_t frames = 1, queries = 256;
  bool json = false;
  bool memory_only = false;
};

void bench_model(const ModelArgs& a) {
  int64_t W = 0, H = 0;
  if (std::sscanf(a.size.c_str(), "%ldx%ld", &W, &H) != 2 || W <= 0 || H <= 0 || W % 14 || H % 14)
    throw Error("--size " + a.size + ": expected WxH, multiples of 14 (e.g. 518x392)");
  model::VggtConfig cfg = a.config.empty() ? model::vggt_1b_config() : model::load_config(a.config);
  const model::HeadSet heads = model::parse_heads(a.heads);
  auto file = std::make_shared<io::SafetensorsFile>(a.weights);
  model::require_valid_checkpoint(*file, model::checkpoint_spec(cfg), heads);
  Context ctx;
  model::Weights weights(ctx, file);
  // Before the images are allocated: the dry run counts its own.
  const model::ResidencyDecision residency =
      model::apply_residency(a.residency, weights, cfg, heads, a.frames, H, W, a.queries);
  if (!a.json && isatty(fileno(stderr))) std::fprintf(stderr, "weights %s\n", residency.reason.c_str());
  auto img = random_floats(size_t(a.frames * 3 * H * W), 5, 0.f, 1.f);
  Tensor images = Tensor::from_host(ctx, {a.frames, 3, H, W}, img.data(), "images");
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
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_gib = double(ru.ru_maxrss) * 1024.0 / double(1ull << 30);
  const auto& mem = ctx.allocator().stats();

  nlohmann::json stages = nlohmann::json::object();
  for (auto& [name, s] : out.stage_seconds) stages[name] = s;
  nlohmann::json j{{"op", "model"}, {"config", cfg.name}, {"frames", a.frames}, {"width", W}, {"height", H},
                   {"heads", heads.to_string()}, {"device", ctx.caps().name}, {"weights_streamed", weights.streaming()},
                   {"residency", model::residency_json(a.residency, residency)},
                   {"memory_only", a.memory_only}, {"seconds", total}, {"stages", stages}, {"peak_device_bytes", mem.peak_in_use},
                   {"peak_device_reserved_bytes", mem.peak_reserved}, {"peak_host_rss_bytes", uint64_t(ru.ru_maxrss) * 1024}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("model %s: S=%lld %lldx%lld, heads %s, on %s (weights %s)%s\n", cfg.name.c_str(), (long long)a.frames,
              (long long)W, (long long)H, heads.to_string().c_str(), ctx.caps().name.c_str(),
              weights.streaming() ? "streamed per module" : "resident",
              a.memory_only ? " — memory only: nothing executed, the times are not the model's" : "");
  std::printf("  weights %s\n", residency.reason.c_str());
  for (auto& [name, s] : out.stage_seconds) std::printf("  %-12s %8.2f s\n", name.c_str(), s);
  std::printf("  %-12s %8.2f s\n", "total", total);
  std::printf("  peak device memory %s (reserved %s), peak host RSS %.2f GiB\n", format_bytes(mem.peak_in_use).c_str(),
              format_bytes(mem.peak_reserved).c_str(), rss_gib);
}

}  // namespace

void add_bench_model(CLI::App* bench) {
  auto a = std::make_shared<ModelArgs>();
  auto* cmd = bench->add_subcommand("model", "the whole VGGT forward pass: time per module and peak memory");
  cmd->add_option("--weights", a->weights, "checkpoint (.safetensors)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--config", a->config, "config.json (default VGGT-1B)")->check(CLI::ExistingFile);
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
