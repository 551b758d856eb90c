// `vggt-edge bench <op> ... [--json]`: median speed of a Vulkan kernel and, in the
// same run, of a CPU reference on all cores (Eigen), with their ratio. Speed is
// measured here, never in unit tests.
#include <Eigen/Core>
#include <cblas.h>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/bench_util.h"
#include "cli/commands.h"
#include "ops/gemm.h"
#include "runtime/context.h"
#include "runtime/recorder.h"

namespace vge::cli {

namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GemmArgs {
  int64_t m = 1374, n = 3072, k = 1024;
  int repeat = 5;
  bool json = false;
  bool bias = true;
};

void bench_gemm(const GemmArgs& a) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Eigen::setNbThreads(threads);
  auto xh = random_floats(size_t(a.m * a.k), 1), wh = random_floats(size_t(a.n * a.k), 2),
       bh = random_floats(size_t(a.n), 3);

  Context ctx;
  Tensor x = Tensor::from_host(ctx, {a.m, a.k}, xh.data(), "x");
  Tensor w = Tensor::from_host(ctx, {a.n, a.k}, wh.data(), "w");
  Tensor b = Tensor::from_host(ctx, {a.n}, bh.data(), "b");
  Tensor y(ctx, {a.m, a.n}, DType::F32, "y");
  Recorder rec(ctx);
  const TensorView bv = b.view();
  auto once = [&] {
    ops::linear(rec, x, w, a.bias ? &bv : nullptr, y);
    rec.run();
  };
  once();  // warm-up: pipeline compilation, first touch of memory
  std::vector<double> wall, gpu;
  for (int i = 0; i < a.repeat; ++i) {
    wall.push_back(time_s(once));
    double us = 0;
    for (auto& r : rec.records()) us += r.gpu_us;
    gpu.push_back(us * 1e-6);
  }
  const double flops = 2.0 * a.m * a.n * a.k;
  const double t_wall = median(wall), t_gpu = median(gpu);

  // Eigen on the CPU, all cores: the same product, same layout.
  Eigen::Map<const RowMajor> X(xh.data(), a.m, a.k), W(wh.data(), a.n, a.k);
  Eigen::Map<const Eigen::RowVectorXf> B(bh.data(), a.n);
  RowMajor Y(a.m, a.n);
  auto ref_once = [&] {
    Y.noalias() = X * W.transpose();
    if (a.bias) Y.rowwise() += B;
  };
  ref_once();
  std::vector<double> ref;
  for (int i = 0; i < a.repeat; ++i) ref.push_back(time_s(ref_once));
  const double t_ref = median(ref);

  // OpenBLAS sgemm (runtime-dispatched AVX2/FMA kernels): the CPU ceiling of LAVAPIPE_NOTES.
  std::vector<float> yb(size_t(a.m * a.n));
  auto blas_once = [&] {
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, int(a.m), int(a.n), int(a.k), 1.0f, xh.data(), int(a.k),
                wh.data(), int(a.k), 0.0f, yb.data(), int(a.n));
  };
  blas_once();
  std::vector<double> blas;
  for (int i = 0; i < a.repeat; ++i) blas.push_back(time_s(blas_once));
  const double t_blas = median(blas);

  // Agreement with the reference (a benchmark of a wrong kernel is worthless).
  auto yh = y.to_host(ctx);
  double max_err = 0, max_ref = 0;
  for (int64_t i = 0; i < a.m * a.n; ++i) {
    max_err = std::max(max_err, double(std::fabs(yh[i] - Y.data()[i])));
    max_ref = std::max(max_ref, double(std::fabs(Y.data()[i])));
  }

  const double gflops = flops / t_wall * 1e-9, ref_gflops = flops / t_ref * 1e-9;
  nlohmann::json out{
      {"op", "gemm"},
      {"m", a.m}, {"n", a.n}, {"k", a.k},
      {"weights", "f32"},
      {"device", ctx.caps().name},
      {"repeat", a.repeat},
      {"ms", t_wall * 1e3},
      {"gflops", gflops},
      {"gpu_ms", t_gpu * 1e3},
      {"gpu_gflops", t_gpu > 0 ? flops / t_gpu * 1e-9 : 0.0},
      {"reference", "eigen"},
      {"reference_threads", threads},
      {"reference_ms", t_ref * 1e3},
      {"reference_gflops", ref_gflops},
      {"ratio", gflops / ref_gflops},
      {"openblas_gflops", flops / t_blas * 1e-9},
      {"ratio_openblas", gflops / (flops / t_blas * 1e-9)},
      {"max_rel_err", max_ref > 0 ? max_err / max_ref : max_err},
  };
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("gemm %lldx%lldx%lld (Y = X·Wᵀ%s) on %s, median of %d\n", (long long)a.m, (long long)a.n,
              (long long)a.k, a.bias ? " + b" : "", ctx.caps().name.c_str(), a.repeat);
  std::printf("  vulkan : %9.2f ms  %7.2f GFLOP/s  (GPU timestamps %.2f ms)\n", t_wall * 1e3, gflops, t_gpu * 1e3);
  std::printf("  eigen  : %9.2f ms  %7.2f GFLOP/s  (%d threads)\n", t_ref * 1e3, ref_gflops, threads);
  std::printf("  openblas:%9.2f ms  %7.2f GFLOP/s  (sgemm, no bias)\n", t_blas * 1e3, flops / t_blas * 1e-9);
  std::printf("  ratio  : %.3f of Eigen, %.3f of OpenBLAS   max rel err %.2e\n", gflops / ref_gflops,
              out["ratio_openblas"].get<double>(), out["max_rel_err"].get<double>());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmark kernels against a CPU reference");
  bench->require_subcommand(1);
  auto g = std::make_shared<GemmArgs>();
  auto* gemm = bench->add_subcommand("gemm", "Y = X·Wᵀ + b (nn.Linear) vs Eigen");
  gemm->add_option("--m", g->m, "rows of X (tokens)")->check(CLI::PositiveNumber);
  gemm->add_option("--n", g->n, "output features")->check(CLI::PositiveNumber);
  gemm->add_option("--k", g->k, "input features")->check(CLI::PositiveNumber);
  gemm->add_option("--repeat", g->repeat, "timed repetitions (median reported)")->check(CLI::PositiveNumber);
  gemm->add_flag("!--no-bias", g->bias, "leave out the bias");
  gemm->add_flag("--json", g->json, "machine-readable output");
  gemm->callback([g] { bench_gemm(*g); });
  add_bench_attention(bench);
  add_bench_model(bench);
  add_bench_kcenter(bench);
}

}  // namespace vge::cli
