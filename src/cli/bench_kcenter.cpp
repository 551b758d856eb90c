// `vggt-edge bench kcenter --n 1500 --dim 1024 --k 30 [--json]`: time to choose k of n
// frames by farthest-first traversal on the Vulkan device (all k steps in one submission)
// and, in the same run, by the CPU reference (select::farthest_first_cpu), with a check
// that both chose the same frames.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/bench_reference.h"
#include "cli/bench_util.h"
#include "cli/commands.h"
#include "ops/kcenter.h"
#include "runtime/context.h"
#include "runtime/recorder.h"
#include "select/kcenter.h"
#include "vggt_edge/error.h"

namespace vge::cli {

namespace {

struct KCenterArgs {
  int64_t n = 1500, dim = 1024, k = 30;
  int repeat = 11;
  bool json = false;
};

void bench_kcenter(const KCenterArgs& a) {
  if (a.k > a.n) throw UsageError("--k must not exceed --n");
  select::Embeddings e;
  e.n = a.n;
  e.dim = a.dim;
  e.data = random_floats(size_t(a.n * a.dim), 1);

  Context ctx;
  Tensor x = Tensor::from_host(ctx, {a.n, a.dim}, e.data.data(), "embeddings");
  ops::KCenterBuffers buffers(ctx, a.n, a.k);
  Recorder rec(ctx);
  ops::FarthestFirstGpu got;
  auto once = [&] {
    ops::record_farthest_first(rec, x, 0, a.k, buffers.views());
    rec.run();
    got = ops::read_farthest_first(ctx, buffers.views(), a.k);
  };
  once();  // warm-up: pipeline compilation
  std::vector<double> wall, gpu;
  for (int i = 0; i < a.repeat; ++i) {
    wall.push_back(time_s(once));
    gpu.push_back(rec.gpu_span_us() * 1e-6);
  }
  // Upload included, for the end-to-end figure a caller pays once per selection.
  const double upload_s = time_s([&] { x.upload(ctx, e.data.data(), e.data.size() * 4); });

  // Correctness against the product's reference (double); speed against what a user would run
  // (fp32 on every core, host ISA: cli/bench_reference.h).
  const select::KCenterResult ref = select::farthest_first_cpu(e, 0, a.k);
  const CpuReferenceInfo ref_info = cpu_reference_info();
  std::vector<double> cpu;
  for (int i = 0; i < a.repeat; ++i)
    cpu.push_back(time_s([&] { (void)reference_farthest_first(e.data.data(), a.n, a.dim, 0, a.k); }));
  const bool same = ref.order == got.order;
  const double t = median(wall), t_gpu = median(gpu), t_cpu = median(cpu);

  nlohmann::json out{{"op", "kcenter"},
                     {"n", a.n}, {"dim", a.dim}, {"k", a.k},
                     {"device", ctx.caps().name},
                     {"repeat", a.repeat},
                     {"dispatches", a.k + 1},
                     {"ms", t * 1e3},
                     {"gpu_ms", t_gpu * 1e3},
                     {"upload_ms", upload_s * 1e3},
                     {"reference", "fp32 farthest-first, OpenMP"}, {"reference_threads", ref_info.threads},
                     {"reference_isa", ref_info.isa}, {"correctness_reference", "select::farthest_first_cpu (double)"},
                     {"reference_ms", t_cpu * 1e3},
                     {"speedup", t_cpu / t},
                     {"same_centres", same},
                     {"radius", got.radius},
                     {"reference_radius", ref.radius}};
  if (a.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("kcenter: choose k=%lld of n=%lld embeddings (D=%lld) on %s, median of %d\n", (long long)a.k,
                (long long)a.n, (long long)a.dim, ctx.caps().name.c_str(), a.repeat);
    std::printf("  vulkan : %8.2f ms  (GPU timestamps %.2f ms, %lld dispatches in one submission; upload %.2f ms)\n",
                t * 1e3, t_gpu * 1e3, (long long)a.k + 1, upload_s * 1e3);
    std::printf("  cpu ref: %8.2f ms  (fp32, %s, %d OpenMP threads)   speedup %.2fx\n", t_cpu * 1e3,
                ref_info.isa.c_str(), ref_info.threads, t_cpu / t);
    std::printf("  centres %s, radius %.6f (cpu %.6f)\n", same ? "identical" : "DIFFER", got.radius, ref.radius);
  }
  if (!same) throw Error("bench kcenter: the GPU chose other centres than the CPU reference");
}

}  // namespace

void add_bench_kcenter(CLI::App* bench) {
  auto a = std::make_shared<KCenterArgs>();
  auto* cmd = bench->add_subcommand("kcenter", "k-center farthest-first selection (GPU) vs the CPU reference");
  cmd->add_option("--n", a->n, "embeddings (frames)")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--dim", a->dim, "embedding dimension")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--k", a->k, "centres to choose")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--repeat", a->repeat, "timed repetitions (median reported)")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_kcenter(*a); });
}

}  // namespace vge::cli
