// `vggt-edge bench gemm`: Y = X·Ŵᵀ + b (nn.Linear) with weights in fp32 / fp16 / int8 / int8g / int4 on
// the device, and in the same run the fp32 product on all CPU cores with OpenBLAS (the reference)
// sgemm (the CPU ceiling of LAVAPIPE_NOTES), with the ratios. The kernel is checked against
// the product with its own (dequantised) weights; the quantisation error against fp32 is
// reported next to it. `--activations f16`: X, Y and R in fp16 storage (fp32 accumulation); the
// check then uses the fp16-rounded X and R, the error against fp32 includes their rounding.
// Kernel / tile: VGGT_EDGE_GEMM_KERNEL, VGGT_EDGE_GEMM_TILE (ops/gemm.h).
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/bench_reference.h"
#include "cli/bench_util.h"
#include "cli/commands.h"
#include "ops/gemm.h"
#include "quant/weight_quant.h"
#include "runtime/context.h"
#include "runtime/recorder.h"
#include "runtime/vk_check.h"

namespace vge::cli {

namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GemmArgs {
  int64_t m = 1374, n = 3072, k = 1024;
  int repeat = 5;
  bool json = false;
  bool bias = true;
  bool residual = false;  // fused residual + LayerScale epilogue
  std::string weights = "f32";
  std::string activations = "f32";  // storage of X, Y and R: f32 or f16
  int64_t group = 64;
  bool int4_offset = true;
  bool plain = false;  // f32: the unprepared [N, K] tensor instead of the device's packed order
};

// The device weight for the format and the fp32 values it represents (what the kernel multiplies by).
struct BenchWeight {
  Tensor f32;
  ops::GemmWeightTensors quant;
  ops::GemmWeight view;
  std::vector<float> effective;
};

BenchWeight make_weight(Context& ctx, const GemmArgs& a, ops::WeightFormat f, const std::vector<float>& wh) {
  BenchWeight b;
  switch (f) {
    case ops::WeightFormat::F32:
      if (a.plain) {  // the nn.Linear weight as is (what ad-hoc fp32 weights use)
        b.f32 = Tensor::from_host(ctx, {a.n, a.k}, wh.data(), "w");
        b.view = b.f32.view();
      } else {  // prepared once for the device (what the model's weights use)
        b.quant = ops::upload_weight_f32(ctx, wh.data(), a.n, a.k, "w");
        b.view = b.quant.weight;
      }
      b.effective = wh;
      break;
    case ops::WeightFormat::F16: {
      std::vector<uint16_t> h(wh.size());
      b.effective.resize(wh.size());
      for (size_t i = 0; i < wh.size(); ++i) {
        h[i] = f32_to_f16(wh[i]);
        b.effective[i] = f16_to_f32(h[i]);
      }
      b.quant = ops::upload_weight_f16(ctx, h.data(), a.n, a.k, "w.f16");
      b.view = b.quant.weight;
      break;
    }
    case ops::WeightFormat::I8: {
      const auto q = quant::quantize_int8(wh, a.n, a.k);
      b.quant = ops::upload_weight_i8(ctx, q.q.data(), q.scale.data(), q.mean.empty() ? nullptr : q.mean.data(), a.n,
                                      a.k, "w.int8");
      b.view = b.quant.weight;
      b.effective = quant::dequantize(q);
      break;
    }
    case ops::WeightFormat::I8G: {
      const auto q = quant::quantize_int8_group(wh, a.n, a.k, a.group);
      b.quant = ops::upload_weight_i8g(ctx, q.q.data(), q.scales.data(), a.n, a.k, a.group, "w.int8g");
      b.view = b.quant.weight;
      b.effective = quant::dequantize(q);
      break;
    }
    case ops::WeightFormat::I4: {
      const auto q = quant::quantize_int4(wh, a.n, a.k, a.group, a.int4_offset);
      b.quant = ops::upload_weight_i4(ctx, q.packed.data(), q.params.data(), a.n, a.k, a.group, "w.int4");
      b.view = b.quant.weight;
      b.effective = quant::dequantize(q);
      break;
    }
  }
  return b;
}

void bench_gemm(const GemmArgs& a) {
  ops::WeightFormat fmt;
  if (!ops::parse_weight_format(a.weights, fmt)) throw UsageError("--weights " + a.weights + ": expected f32, f16, int8, int8g or int4");
  if (a.activations != "f32" && a.activations != "f16")
    throw UsageError("--activations " + a.activations + ": expected f32 or f16");
  const DType act = a.activations == "f16" ? DType::F16 : DType::F32;
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Eigen::setNbThreads(threads);
  const CpuReferenceInfo ref_info = cpu_reference_info();
  auto xh = random_floats(size_t(a.m * a.k), 1), wh = random_floats(size_t(a.n * a.k), 2),
       bh = random_floats(size_t(a.n), 3), gh = random_floats(size_t(a.n), 4), rh = random_floats(size_t(a.m * a.n), 5);

  Context ctx;
  const BenchWeight w = make_weight(ctx, a, fmt, wh);
  const ops::GemmPlan plan = ops::gemm_plan(ctx, fmt, a.k, a.residual, act);
  Tensor x = Tensor::from_host(ctx, {a.m, a.k}, xh.data(), "x", act);
  Tensor b = Tensor::from_host(ctx, {a.n}, bh.data(), "b");
  Tensor gamma = Tensor::from_host(ctx, {a.n}, gh.data(), "gamma");
  Tensor res = Tensor::from_host(ctx, {a.m, a.n}, rh.data(), "residual", act);
  Tensor y(ctx, {a.m, a.n}, act, "y");
  Recorder rec(ctx);
  const TensorView bv = b.view(), gv = gamma.view(), rv = res.view();
  ops::LinearEpilogue epi;
  if (a.residual) {
    epi.residual = &rv;
    epi.gamma = &gv;
  }
  auto once = [&] {
    ops::linear(rec, x, w.view, a.bias ? &bv : nullptr, y, epi);
    rec.run();
  };
  const DeviceTimes dev = time_on_device(rec, a.repeat, once);
  const double flops = 2.0 * a.m * a.n * a.k;
  // Bytes one product reads and writes (X, weights, Y, and R with --residual): ops::linear's DispatchInfo.
  const double bytes = double(dtype_size(act)) * (double(a.m) * a.k + double(a.m) * a.n * (a.residual ? 2 : 1)) +
                       double(w.view.device_bytes());
  const double t_wall = dev.wall_s, t_gpu = dev.gpu_s;

  // Eigen: the fp32 product for the agreement checks below (not timed: Eigen here is built for
  // baseline x86-64, slower than what a user would run; the speed reference is OpenBLAS).
  Eigen::Map<const RowMajor> X(xh.data(), a.m, a.k), W(wh.data(), a.n, a.k);
  Eigen::Map<const Eigen::RowVectorXf> B(bh.data(), a.n);
  RowMajor Y(a.m, a.n);
  auto ref_once = [&] {
    Y.noalias() = X * W.transpose();
    if (a.bias) Y.rowwise() += B;
  };
  ref_once();

  // OpenBLAS sgemm (kernels chosen at run time for this CPU, all its threads): the reference.
  // Without OpenBLAS (cli/bench_reference.h) nothing is timed against: Eigen here is no reference.
  std::vector<float> yb(size_t(a.m * a.n));
  auto blas_once = [&] { reference_sgemm(true, a.m, a.n, a.k, 1.0f, xh.data(), wh.data(), yb.data()); };
  double t_blas = 0;
  if (ref_info.timed()) {
    blas_once();
    std::vector<double> blas;
    for (int i = 0; i < a.repeat; ++i) blas.push_back(time_s(blas_once));
    t_blas = median(blas);
  }

  // Agreement: with the kernel's own weights (a benchmark of a wrong kernel is worthless), and
  // the quantisation error against the fp32 product.
  // What the device holds: fp16 activations are X and R rounded once.
  auto stored = [&](std::vector<float> v) {
    if (act == DType::F16)
      for (float& f : v) f = f16_to_f32(f32_to_f16(f));
    return v;
  };
  const std::vector<float> xs = stored(xh), rs = stored(rh);
  Eigen::Map<const RowMajor> Xs(xs.data(), a.m, a.k), Wq(w.effective.data(), a.n, a.k);
  RowMajor Yq = Xs * Wq.transpose();
  if (a.bias) Yq.rowwise() += B;
  auto finish = [&](RowMajor& m, const std::vector<float>& r) {
    if (!a.residual) return;
    Eigen::Map<const Eigen::RowVectorXf> G(gh.data(), a.n);
    Eigen::Map<const RowMajor> R(r.data(), a.m, a.n);
    m = R + (m.array().rowwise() * G.array()).matrix();
  };
  RowMajor Yf = Y;
  finish(Yq, rs);
  finish(Yf, rh);
  auto yh = y.to_host(ctx);
  double max_err = 0, max_ref = 0, q_se = 0, q_ss = 0;
  for (int64_t i = 0; i < a.m * a.n; ++i) {
    max_err = std::max(max_err, double(std::fabs(yh[i] - Yq.data()[i])));
    max_ref = std::max(max_ref, double(std::fabs(Yq.data()[i])));
    const double d = double(yh[i]) - Yf.data()[i];
    q_se += d * d;
    q_ss += double(Yf.data()[i]) * Yf.data()[i];
  }

  const double gflops = flops / t_wall * 1e-9, blas_gflops = ref_info.timed() ? flops / t_blas * 1e-9 : 0.0;
  nlohmann::json out{
      {"op", "gemm"},
      {"m", a.m}, {"n", a.n}, {"k", a.k},
      {"weights", ops::weight_format_name(fmt)},
      {"activations", a.activations},
      {"group", fmt == ops::WeightFormat::I4 || fmt == ops::WeightFormat::I8G ? a.group : 0},
      {"epilogue", a.residual ? "bias+residual+layerscale" : (a.bias ? "bias" : "none")},
      {"kernel", ops::gemm_kernel_name(plan.kernel)},
      {"packed", w.view.packed_lanes != 0},
      {"tile", std::to_string(plan.tile.tm) + "x" + std::to_string(plan.tile.tn) +
                   (plan.kernel == ops::GemmKernel::CoopMat
                        ? " of " + to_string(plan.coopmat) + " matrices"
                        : std::string())},
      {"device", ctx.caps().name},
      {"weight_bytes", w.view.device_bytes()},
      {"repeat", a.repeat},
      {"ms", t_wall * 1e3},
      {"gflops", gflops},
      {"bytes", bytes},
      {"gbps", bytes / t_wall * 1e-9},
      {"gpu_ms", t_gpu * 1e3},
      {"gpu_gflops", t_gpu > 0 ? flops / t_gpu * 1e-9 : 0.0},
      {"reference", ref_info.timed() ? "openblas sgemm (" + ref_info.blas + ")" : ref_info.blas_or_why()},
      {"reference_threads", ref_info.threads},
      {"reference_isa", ref_info.isa},
      {"reference_ms", ref_info.figure(t_blas * 1e3)},
      {"reference_gflops", ref_info.figure(blas_gflops)},
      {"ratio", ref_info.figure(gflops / blas_gflops)},
      {"openblas_gflops", ref_info.figure(blas_gflops)},
      {"ratio_openblas", ref_info.figure(gflops / blas_gflops)},
      {"max_rel_err", max_ref > 0 ? max_err / max_ref : max_err},
      {"quant_rel_rmse_vs_f32", q_ss > 0 ? std::sqrt(q_se / q_ss) : 0.0},
  };
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("gemm %lldx%lldx%lld (Y = X·Wᵀ%s%s) weights %s%s (%s), activations %s, on %s, kernel %s %s, median of %d\n",
              (long long)a.m, (long long)a.n, (long long)a.k, a.bias ? " + b" : "",
              a.residual ? ", Y = R + γ⊙Y" : "", ops::weight_format_name(fmt), w.view.packed_lanes ? " packed" : "",
              format_bytes(w.view.device_bytes()).c_str(), a.activations.c_str(), ctx.caps().name.c_str(), ops::gemm_kernel_name(plan.kernel),
              out["tile"].get<std::string>().c_str(), a.repeat);
  std::printf("  vulkan : %9.2f ms  %7.2f GFLOP/s  %6.2f GB/s  (GPU timestamps %.2f ms)\n", t_wall * 1e3, gflops,
              bytes / t_wall * 1e-9, t_gpu * 1e3);
  if (ref_info.timed()) {
    std::printf("  openblas:%9.2f ms  %7.2f GFLOP/s  (sgemm fp32, no bias; %s)\n", t_blas * 1e3, blas_gflops,
                ref_info.blas.c_str());
    std::printf("  ratio  : %.3f of OpenBLAS   ", gflops / blas_gflops);
  } else {
    std::printf("  openblas: %s\n  ", ref_info.text().c_str());
  }
  std::printf("max rel err %.2e (vs own weights), rel RMSE %.2e vs fp32\n", out["max_rel_err"].get<double>(),
              out["quant_rel_rmse_vs_f32"].get<double>());
}

}  // namespace

void add_bench_gemm(CLI::App* bench) {
  auto g = std::make_shared<GemmArgs>();
  auto* gemm = bench->add_subcommand("gemm", "Y = X·Wᵀ + b (nn.Linear), fp32/fp16/int8/int8g/int4 weights, vs OpenBLAS");
  gemm->add_option("--m", g->m, "rows of X (tokens)")->check(CLI::PositiveNumber);
  gemm->add_option("--n", g->n, "output features")->check(CLI::PositiveNumber);
  gemm->add_option("--k", g->k, "input features")->check(CLI::PositiveNumber);
  gemm->add_option("--repeat", g->repeat, "timed repetitions (median reported)")->check(CLI::PositiveNumber);
  gemm->add_option("--weights", g->weights, "weight format on the device: f32, f16, int8, int8g (int8, a scale per group of --group), int4");
  gemm->add_option("--activations", g->activations, "storage of X, Y and the residual: f32 or f16 (fp32 accumulation)")
      ->check(CLI::IsMember({"f32", "f16"}));
  gemm->add_option("--group", g->group, "int4, int8g: group size along K (32, 64, 128)")->check(CLI::IsMember({32, 64, 128}));
  gemm->add_flag("!--no-offset", g->int4_offset, "int4: symmetric groups (scale only)");
  gemm->add_flag("--plain", g->plain, "f32: use the [N, K] tensor as is, not the device's prepared order");
  gemm->add_flag("!--no-bias", g->bias, "leave out the bias");
  gemm->add_flag("--residual", g->residual, "fused epilogue Y = R + γ ⊙ (X·Wᵀ + b) (Block's LayerScale residual)");
  gemm->add_flag("--json", g->json, "machine-readable output");
  gemm->callback([g] { bench_gemm(*g); });
}

}  // namespace vge::cli
