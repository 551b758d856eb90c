// `vggt-edge bench conv`: the DPT heads' Conv2d (NHWC im2col + GEMM, ops/conv2d.h) vs the same
// convolution on all CPU cores with Eigen (im2col into a matrix, then one GEMM — how CPU
// frameworks lower a 3×3 conv), on the real graph's shapes. Defaults: a refinenet residual conv
// unit of VGGT-1B at 518×392 (3×3, 256 → 256 channels on the 4× patch grid, 148×112).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/bench_reference.h"
#include "cli/bench_util.h"
#include "cli/commands.h"
#include "ops/conv2d.h"
#include "ops/gemm_weight.h"
#include "runtime/context.h"
#include "vggt_edge/error.h"

namespace vge::cli {

namespace {

struct ConvArgs {
  int64_t frames = 1, h = 148, w = 112, c = 256, oc = 256, k = 3, stride = 1, pad = 1;
  int repeat = 3;
  bool json = false;
};

void bench_conv(const ConvArgs& a) {
  const int64_t OH = (a.h + 2 * a.pad - a.k) / a.stride + 1, OW = (a.w + 2 * a.pad - a.k) / a.stride + 1;
  if (OH <= 0 || OW <= 0) throw UsageError("bench conv: the kernel does not fit the padded input");
  const int64_t rows = a.frames * OH * OW, K = a.k * a.k * a.c;
  const auto x = random_floats(size_t(a.frames * a.h * a.w * a.c), 11);
  const auto w = random_floats(size_t(a.oc * a.c * a.k * a.k), 12, -0.05f, 0.05f);  // [OC, C, KH, KW]
  const auto b = random_floats(size_t(a.oc), 13);
  const auto wg = ops::conv_weight_to_gemm(w, a.oc, a.c, a.k, a.k);  // [OC, KH*KW*C]

  Context ctx;
  Tensor tx = Tensor::from_host(ctx, {a.frames, a.h, a.w, a.c}, x.data(), "x");
  Tensor tb = Tensor::from_host(ctx, {a.oc}, b.data(), "b");
  ops::GemmWeightTensors tw = ops::upload_weight_f32(ctx, wg.data(), a.oc, K, "w");  // as the model loads it
  Tensor ty(ctx, {a.frames, OH, OW, a.oc}, DType::F32, "y");
  Recorder rec(ctx);
  const TensorView bias = tb.view();
  auto once = [&] {
    ops::conv2d(rec, tx, tw.weight, &bias, {a.k, a.k, a.stride, a.pad}, ty);
    rec.run();
  };
  const DeviceTimes dev = time_on_device(rec, a.repeat, once);

  // The reference: im2col [rows, K] in the same column order, then col · Wᵀ + b (how CPU
  // frameworks run a conv; cli/bench_reference.h: OpenBLAS + OpenMP, host ISA).
  const CpuReferenceInfo ref_info = cpu_reference_info();
  std::vector<float> Y(size_t(rows * a.oc));
  auto ref_once = [&] {
    reference_conv_nhwc(x.data(), a.frames, a.h, a.w, a.c, wg.data(), b.data(), a.oc, a.k, a.stride, a.pad, Y.data());
  };
  ref_once();  // the answer to check, with or without OpenBLAS; timed only with it
  std::vector<double> ref;
  for (int i = 0; ref_info.timed() && i < a.repeat; ++i) ref.push_back(time_s(ref_once));

  const auto got = ty.to_host(ctx);
  double max_err = 0, max_ref = 0;
  for (int64_t i = 0; i < rows * a.oc; ++i) {
    max_err = std::max(max_err, double(std::fabs(got[size_t(i)] - Y[size_t(i)])));
    max_ref = std::max(max_ref, double(std::fabs(Y[size_t(i)])));
  }
  const double flops = 2.0 * double(rows) * double(K) * double(a.oc);
  const double t_wall = dev.wall_s, t_gpu = dev.gpu_s, t_ref = ref_info.timed() ? median(ref) : 0.0;
  const double gflops = flops / t_wall * 1e-9, ref_gflops = ref_info.timed() ? flops / t_ref * 1e-9 : 0.0;
  // Bytes an ideal conv moves: input, weight and output once.
  const double bytes = 4.0 * (double(x.size()) + double(wg.size()) + double(rows * a.oc));
  nlohmann::json out{{"op", "conv2d"},        {"frames", a.frames},
                     {"h", a.h},              {"w", a.w},
                     {"c", a.c},              {"oc", a.oc},
                     {"k", a.k},              {"stride", a.stride},
                     {"pad", a.pad},          {"device", ctx.caps().name},
                     {"ms", t_wall * 1e3},    {"gpu_ms", t_gpu * 1e3},
                     {"gflops", gflops},      {"gb_per_s", bytes / t_wall * 1e-9},
                     {"reference", "openblas-im2col-gemm"}, {"reference_threads", ref_info.threads},
                     {"reference_isa", ref_info.isa}, {"reference_blas", ref_info.blas_or_why()},
                     {"reference_ms", ref_info.figure(t_ref * 1e3)}, {"reference_gflops", ref_info.figure(ref_gflops)},
                     {"ratio", ref_info.figure(gflops / ref_gflops)}, {"max_rel_err", max_ref > 0 ? max_err / max_ref : max_err}};
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("conv2d %lldx%lldx%lldx%lld -> %lld channels, %lldx%lld stride %lld pad %lld (NHWC) on %s, median of %d\n",
              (long long)a.frames, (long long)a.h, (long long)a.w, (long long)a.c, (long long)a.oc, (long long)a.k,
              (long long)a.k, (long long)a.stride, (long long)a.pad, ctx.caps().name.c_str(), a.repeat);
  std::printf("  vulkan : %9.2f ms  %7.2f GFLOP/s  (GPU timestamps %.2f ms; im2col + GEMM)\n", t_wall * 1e3, gflops,
              t_gpu * 1e3);
  if (ref_info.timed()) {
    std::printf("  cpu ref: %9.2f ms  %7.2f GFLOP/s  (im2col + GEMM; %s)\n", t_ref * 1e3, ref_gflops, ref_info.text().c_str());
    std::printf("  ratio  : %.3f of the CPU reference   ", gflops / ref_gflops);
  } else {
    std::printf("  cpu ref: %s\n  ", ref_info.text().c_str());
  }
  std::printf("max rel err %.2e\n", out["max_rel_err"].get<double>());
}

}  // namespace

void add_bench_conv(CLI::App* bench) {
  auto a = std::make_shared<ConvArgs>();
  auto* cmd = bench->add_subcommand("conv", "Conv2d (NHWC im2col + GEMM) vs Eigen im2col + GEMM");
  cmd->add_option("--frames", a->frames, "frames (batch)")->check(CLI::PositiveNumber);
  cmd->add_option("--h", a->h, "input height")->check(CLI::PositiveNumber);
  cmd->add_option("--w", a->w, "input width")->check(CLI::PositiveNumber);
  cmd->add_option("--c", a->c, "input channels")->check(CLI::PositiveNumber);
  cmd->add_option("--oc", a->oc, "output channels")->check(CLI::PositiveNumber);
  cmd->add_option("--k", a->k, "kernel size (square)")->check(CLI::PositiveNumber);
  cmd->add_option("--stride", a->stride, "stride")->check(CLI::PositiveNumber);
  cmd->add_option("--pad", a->pad, "zero padding")->check(CLI::NonNegativeNumber);
  cmd->add_option("--repeat", a->repeat, "timed repetitions")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_conv(*a); });
}

}  // namespace vge::cli
