// `vggt-edge profile`: where the GPU time goes, dispatch by dispatch, against the device's roof.
//   profile --weights W [--config C] [--frames S] [--size WxH]   the whole model (random images)
//   profile --op gemm|attention|conv|layernorm|softmax|add|gelu [--shape ...]   one op
//   profile --load a.json                                        a saved profile (with --compare)
// [--repeat N] [--warmup N] [--trace trace.json] [--json] [--save p.json] [--compare other.json]
// Warm-up runs come first; the table aggregates the timed runs by op and shape (src/profile).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "io/atomic_file.h"
#include "io/output_rule.h"
#include "profile/compare.h"
#include "profile/profile_run.h"
#include "profile/report_text.h"
#include "runtime/context.h"
#include "runtime/vk_check.h"

namespace vge::cli {

namespace {

struct ProfileArgs {
  std::string weights, config, size, heads = "camera,depth,point", residency = "auto";
  int64_t frames = 1, queries = 256;
  std::string op, shape;
  std::string load, compare, trace, save;
  int repeat = 0;  // 0: 1 for the model, 5 for one op
  int warmup = 1;
  size_t top = 20;
  double roof_ms = 40;
  bool no_roof = false, json = false, overwrite = false;
};

void write_json(const std::string& path, const nlohmann::json& j, bool overwrite) {
  io::write_file_atomic(path, j.dump(1) + "\n", overwrite);
}

profile::Profile measure(const ProfileArgs& a, std::string& trace_written) {
  if (a.weights.empty() == a.op.empty()) throw UsageError("profile: give either --weights (the model) or --op (one op)");
  Context ctx;
  if (!ctx.caps().timestamps)
    throw Error(ctx.caps().name + ": the compute queue has no timestamps (timestampValidBits = 0); nothing to profile");
  const bool tty = !a.json && isatty(fileno(stderr));
  const int repeats = a.repeat ? a.repeat : (a.op.empty() ? 1 : 5);

  // The op's inputs first: a bad --op or --shape fails before the roof's seconds are spent.
  std::unique_ptr<profile::OpWorkload> workload;
  if (!a.op.empty()) workload = std::make_unique<profile::OpWorkload>(profile::make_op_workload(ctx, a.op, a.shape));
  profile::Roof roof;
  if (!a.no_roof) {
    if (tty) std::fprintf(stderr, "  measuring the roof...\r");
    roof = profile::measure_roof(ctx, {a.roof_ms, 3, 0});
  }
  profile::TimedRuns runs;
  if (workload) {
    runs = profile::run_op(ctx, *workload, a.warmup, repeats);
  } else {
    profile::ModelRunOptions o{a.weights, a.config, a.frames, 0, 0, a.heads, a.residency, a.warmup, repeats, a.queries};
    if (!a.size.empty() && std::sscanf(a.size.c_str(), "%ldx%ld", &o.width, &o.height) != 2)
      throw UsageError("--size " + a.size + ": expected WxH, multiples of 14 (e.g. 518x392)");
    const profile::ProgressFn progress = [tty](const std::string& what, int64_t done, int64_t total) {
      if (tty) std::fprintf(stderr, "\r  %-28s %lld/%lld   ", what.c_str(), (long long)done, (long long)total);
    };
    runs = profile::run_model(ctx, o, progress);
    if (tty) std::fprintf(stderr, "\n");
  }
  profile::Profile p = profile::to_profile(ctx, runs, a.warmup, repeats);
  p.roof = roof;
  if (!a.trace.empty()) {
    write_json(a.trace, profile::chrome_trace(runs.records, runs.host, ctx.caps().name), a.overwrite);
    trace_written = a.trace;
  }
  return p;
}

void profile_command(const ProfileArgs& a) {
  for (const auto& in : {a.weights, a.config, a.load, a.compare}) io::note_input(in);
  // Before any work: a refused output path fails at once (and again when written).
  if (!a.trace.empty()) io::check_output(a.trace, a.overwrite, "--trace");
  if (!a.save.empty()) io::check_output(a.save, a.overwrite, "--save");
  std::string trace_written;
  profile::Profile p;
  if (!a.load.empty()) {
    if (!a.weights.empty() || !a.op.empty()) throw UsageError("profile: --load replaces measuring; drop --weights / --op");
    p = profile::load_profile(a.load);
  } else {
    p = measure(a, trace_written);
  }
  std::unique_ptr<profile::Comparison> cmp;
  if (!a.compare.empty())
    cmp = std::make_unique<profile::Comparison>(profile::compare_profiles(p, profile::load_profile(a.compare)));
  nlohmann::json j = profile::to_json(p);
  if (!a.save.empty()) write_json(a.save, j, a.overwrite);
  if (a.json) {
    if (cmp) j["compare"] = profile::to_json(*cmp);
    if (!trace_written.empty()) j["trace"] = trace_written;
    std::cout << j.dump(1) << "\n";
    return;
  }
  if (p.roof.valid()) profile::print_roof(stdout, p.roof);
  profile::print_profile(stdout, p, a.top);
  if (cmp) profile::print_comparison(stdout, *cmp, a.compare, a.top);
  if (!trace_written.empty()) std::printf("trace: %s (open in https://ui.perfetto.dev or chrome://tracing)\n", trace_written.c_str());
  if (!a.save.empty()) std::printf("profile: %s\n", a.save.c_str());
}

}  // namespace

void add_profile_command(CLI::App& app) {
  auto a = std::make_shared<ProfileArgs>();
  auto* cmd = app.add_subcommand("profile", "GPU time per dispatch by op and shape, against the device's roofline");
  cmd->add_option("--weights", a->weights, "checkpoint (.safetensors): profile the whole model");
  cmd->add_option("--config", a->config, "config.json (default VGGT-1B)");
  cmd->add_option("--frames", a->frames, "frames S (random images)")->check(CLI::PositiveNumber);
  cmd->add_option("--size", a->size, "WxH, multiples of 14 (default: the config's img_size, square)");
  cmd->add_option("--heads", a->heads, "heads to run (default camera,depth,point)");
  cmd->add_option("--queries", a->queries, "track head: query points, on a grid over frame 0 (default 256)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--weights-residency", a->residency, "auto | stream | resident");
  cmd->add_option("--op", a->op, "profile one op: linear|gemm, attention, conv, layernorm, softmax, add, gelu");
  cmd->add_option("--shape", a->shape, "the op's shape: gemm MxNxK, attention BxNxHxD, conv FxHxWxCxOC, "
                                       "layernorm/softmax RxC, add/gelu N (default: VGGT-1B's)");
  cmd->add_option("--load", a->load, "a saved profile JSON instead of measuring (with --compare)");
  cmd->add_option("--repeat", a->repeat, "timed runs (default 1 for the model, 5 for an op)")->check(CLI::PositiveNumber);
  cmd->add_option("--warmup", a->warmup, "untimed runs first (default 1)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--trace", a->trace, "write a Chrome trace-event JSON (Perfetto, chrome://tracing)");
  cmd->add_option("--save", a->save, "also write the profile JSON to this file");
  cmd->add_option("--compare", a->compare, "a profile JSON to compare with: per-op speed-ups");
  cmd->add_option("--top", a->top, "rows of the op table (default 20)");
  cmd->add_option("--roof-ms", a->roof_ms, "duration of each roof microbenchmark dispatch (default 40 ms)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-roof", a->no_roof, "skip the roofline microbenchmarks");
  cmd->add_flag("--overwrite", a->overwrite, "replace existing --trace / --save files (never an input)");
  cmd->add_flag("--json", a->json, "machine-readable output (the profile JSON)");
  cmd->callback([a] { profile_command(*a); });
}

}  // namespace vge::cli
