#include "profile/profile_run.h"

#include <memory>
#include <random>

#include "io/safetensors.h"
#include "model/config.h"
#include "model/residency.h"
#include "model/vggt.h"
#include "runtime/context.h"
#include "vggt_edge/error.h"

namespace vge::profile {

namespace {

std::vector<float> random_images(size_t n) {
  std::mt19937 rng(5);  // fixed: every profile sees the same images
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

// One forward pass's host spans: the model's stages (consecutive laps from t0) and the
// aggregator's blocks (between its progress reports).
struct ForwardTimeline {
  double t0 = 0;
  double block_mark = 0;
  std::vector<HostSpan> spans;
};

}  // namespace

TimedRuns run_model(Context& ctx, const ModelRunOptions& o, const ProgressFn& progress) {
  const model::VggtConfig cfg = o.config.empty() ? model::vggt_1b_config() : model::load_config(o.config);
  const int64_t W = o.width ? o.width : cfg.img_size, H = o.height ? o.height : cfg.img_size;
  if (W % 14 || H % 14) throw Error("image size " + std::to_string(W) + "x" + std::to_string(H) + ": multiples of 14 expected");
  const model::HeadSet heads = model::parse_heads(o.heads);
  auto file = std::make_shared<io::SafetensorsFile>(o.weights);
  model::Weights weights(ctx, file);
  const model::ResidencyDecision residency =
      model::apply_residency(o.residency, weights, cfg, heads, o.frames, H, W, o.queries);
  const auto img = random_images(size_t(o.frames * 3 * H * W));
  Tensor images = Tensor::from_host(ctx, {o.frames, 3, H, W}, img.data(), "images");
  model::Vggt vggt(weights, cfg, heads);
  const model::QueryPoints queries = model::grid_query_points(o.queries, W, H);
  Recorder rec(ctx);

  TimedRuns out;
  out.workload = {{"kind", "model"}, {"config", cfg.name}, {"weights", o.weights}, {"frames", o.frames},
                  {"width", W}, {"height", H}, {"heads", heads.to_string()},
                  {"weights_streamed", residency.stream}};
  for (int run = 0; run < o.warmup + o.repeats; ++run) {
    const bool timed = run >= o.warmup;
    const std::string label = timed ? "run " + std::to_string(run - o.warmup + 1) : "warm-up " + std::to_string(run + 1);
    rec.keep_history(timed);
    ForwardTimeline tl;
    tl.t0 = host_now_us();
    tl.block_mark = tl.t0;
    const model::Progress on_progress = [&](const std::string& stage, int64_t done, int64_t total) {
      const double now = host_now_us();
      if (stage == "patch_embed" && done == total) tl.block_mark = now;
      if (stage == "aggregator") {
        tl.spans.push_back({"aggregator blocks", "block " + std::to_string(done - 1), tl.block_mark, now});
        tl.block_mark = now;
      }
      if (progress) progress(label + " " + stage, done, total);
    };
    const auto result = vggt.forward(rec, images, nullptr, on_progress, &queries);
    const double t1 = host_now_us();
    if (!timed) continue;
    out.run_ends.push_back(rec.history().size());
    out.host.push_back({"runs", label, tl.t0, t1});
    double at = tl.t0;
    for (size_t i = 0; i < result.stage_seconds.size(); ++i) {
      const auto& [name, s] = result.stage_seconds[i];
      out.host.push_back({"stages", name, at, at + s * 1e6});
      at += s * 1e6;
      if (out.stages.size() <= i) out.stages.push_back({name, 0});
      out.stages[i].seconds += s / o.repeats;
    }
    out.host.insert(out.host.end(), tl.spans.begin(), tl.spans.end());
    out.host_seconds += (t1 - tl.t0) * 1e-6 / o.repeats;
  }
  out.records = rec.history();
  return out;
}

TimedRuns run_op(Context& ctx, const OpWorkload& w, int warmup, int repeats) {
  Recorder rec(ctx);
  TimedRuns out;
  out.workload = {{"kind", "op"}, {"op", w.op}, {"shape", w.shape}};
  for (int run = 0; run < warmup + repeats; ++run) {
    const bool timed = run >= warmup;
    rec.keep_history(timed);
    const double t0 = host_now_us();
    w.record(rec);
    rec.run();
    const double t1 = host_now_us();
    if (!timed) continue;
    out.run_ends.push_back(rec.history().size());
    out.host.push_back({"runs", "run " + std::to_string(run - warmup + 1), t0, t1});
    out.host_seconds += (t1 - t0) * 1e-6 / repeats;
  }
  out.records = rec.history();
  return out;
}

Profile to_profile(const Context& ctx, const TimedRuns& runs, int warmup, int repeats) {
  Profile p = summarize(runs.records, repeats);
  p.device = ctx.caps().name;
  p.driver = ctx.caps().driver_name + (ctx.caps().driver_info.empty() ? "" : " " + ctx.caps().driver_info);
  p.timestamp_period_ns = ctx.caps().timestamp_period_ns;
  p.timestamp_valid_bits = ctx.caps().timestamp_valid_bits;
  p.workload = runs.workload;
  p.warmup = warmup;
  p.host_seconds = runs.host_seconds;
  p.stages = runs.stages;
  size_t begin = 0;
  for (size_t end : runs.run_ends) {
    p.run_timing.push_back(check_timing({runs.records.begin() + begin, runs.records.begin() + end}));
    begin = end;
  }
  return p;
}

}  // namespace vge::profile
