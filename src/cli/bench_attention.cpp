// `vggt-edge bench attention`: the fused flash-style kernel vs a materialised
// softmax(QKᵀ)V on all cores (OpenBLAS + OpenMP, cli/bench_reference.h), on VGGT's shapes (1374 tokens per 518²
// frame; global attention over S frames = one batch of S*1374 tokens).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/bench_reference.h"
#include "cli/bench_util.h"
#include "cli/commands.h"
#include "ops/attention.h"
#include "runtime/context.h"

namespace vge::cli {

namespace {

struct AttnArgs {
  int64_t tokens = 1374, heads = 16, dim = 64, batches = 1;
  int repeat = 3;
  bool json = false;
};

void bench_attention(const AttnArgs& a) {
  const int64_t C = a.heads * a.dim, N = a.tokens, B = a.batches;
  auto qkv = random_floats(size_t(B * N * 3 * C), 7);
  Context ctx;
  Tensor t = Tensor::from_host(ctx, {B, N, 3 * C}, qkv.data(), "qkv");
  Tensor o(ctx, {B, N, C}, DType::F32, "o");
  Recorder rec(ctx);
  auto once = [&] {
    ops::attention_qkv(rec, t, a.heads, o);
    rec.run();
  };
  const DeviceTimes dev = time_on_device(rec, a.repeat, once);
  const double flops = 4.0 * B * a.heads * double(N) * N * a.dim;
  const double t_wall = dev.wall_s, t_gpu = dev.gpu_s;

  // The reference: per (batch, head) S = Q·Kᵀ·scale (N×N materialised), row softmax, S·V, as
  // PyTorch's explicit attention does (cli/bench_reference.h: OpenBLAS + OpenMP, host ISA).
  const CpuReferenceInfo ref_info = cpu_reference_info();
  std::vector<float> ref_out(size_t(B * N * C));
  auto ref_once = [&] { reference_attention(qkv.data(), B, N, a.heads, a.dim, ref_out.data()); };
  ref_once();  // the answer to check, with or without OpenBLAS; timed only with it
  std::vector<double> ref;
  for (int i = 0; ref_info.timed() && i < a.repeat; ++i) ref.push_back(time_s(ref_once));
  const double t_ref = ref_info.timed() ? median(ref) : 0.0;

  auto oh = o.to_host(ctx);
  double max_err = 0, max_ref = 0;
  for (size_t i = 0; i < ref_out.size(); ++i) {
    max_err = std::max(max_err, double(std::fabs(oh[i] - ref_out[i])));
    max_ref = std::max(max_ref, double(std::fabs(ref_out[i])));
  }
  const double gflops = flops / t_wall * 1e-9, ref_gflops = ref_info.timed() ? flops / t_ref * 1e-9 : 0.0;
  // Memory: the kernel's working set is O(N·d); the reference holds N×N scores.
  const double kernel_bytes = 4.0 * B * N * 4 * C, ref_scores_bytes = 4.0 * N * N;
  nlohmann::json out{{"op", "attention"}, {"batches", B}, {"tokens", N}, {"heads", a.heads}, {"head_dim", a.dim},
                     {"device", ctx.caps().name}, {"ms", t_wall * 1e3}, {"gflops", gflops},
                     {"gpu_ms", t_gpu * 1e3}, {"gb_per_s", kernel_bytes / t_wall * 1e-9},
                     {"reference", "openblas-materialised"}, {"reference_threads", ref_info.threads},
                     {"reference_isa", ref_info.isa}, {"reference_blas", ref_info.blas_or_why()},
                     {"reference_ms", ref_info.figure(t_ref * 1e3)}, {"reference_gflops", ref_info.figure(ref_gflops)}, {"ratio", ref_info.figure(gflops / ref_gflops)},
                     {"reference_score_bytes", ref_scores_bytes}, {"max_rel_err", max_ref > 0 ? max_err / max_ref : max_err}};
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("attention %lld batch x %lld heads x %lld tokens x d%lld on %s, median of %d\n", (long long)B,
              (long long)a.heads, (long long)N, (long long)a.dim, ctx.caps().name.c_str(), a.repeat);
  std::printf("  vulkan : %9.2f ms  %7.2f GFLOP/s  (GPU timestamps %.2f ms), O(N·d) memory\n", t_wall * 1e3, gflops, t_gpu * 1e3);
  if (ref_info.timed()) {
    std::printf("  cpu ref: %9.2f ms  %7.2f GFLOP/s  (%s; %s of scores per head)\n", t_ref * 1e3, ref_gflops,
                ref_info.text().c_str(), format_bytes(uint64_t(ref_scores_bytes)).c_str());
    std::printf("  ratio  : %.3f of the CPU reference   ", gflops / ref_gflops);
  } else {
    std::printf("  cpu ref: %s\n  ", ref_info.text().c_str());
  }
  std::printf("max rel err %.2e\n", out["max_rel_err"].get<double>());
}

}  // namespace

void add_bench_attention(CLI::App* bench) {
  auto a = std::make_shared<AttnArgs>();
  auto* cmd = bench->add_subcommand("attention", "fused softmax(QKᵀ)V vs a materialised OpenBLAS reference");
  cmd->add_option("--tokens", a->tokens, "tokens per batch (1374 = one 518x518 frame; S*1374 = global)")->check(CLI::PositiveNumber);
  cmd->add_option("--heads", a->heads, "heads")->check(CLI::PositiveNumber);
  cmd->add_option("--dim", a->dim, "head dim (multiple of 4)")->check(CLI::PositiveNumber);
  cmd->add_option("--batches", a->batches, "batches (frames for frame attention)")->check(CLI::PositiveNumber);
  cmd->add_option("--repeat", a->repeat, "timed repetitions")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_attention(*a); });
}

}  // namespace vge::cli
