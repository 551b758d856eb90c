// `vggt-edge quantize --weights IN --out OUT --scheme paper-int8|int8|int4 [--group 64]`:
//   int8 / int4   ONE safetensors file the engine loads directly, weights staying quantised on
//                 the device (quant/quantized_file.h; quant/quantize_checkpoint.h)
//   paper-int8    the paper's scheme: OUT is a folder of per-tensor files + manifest.json
//                 (quant/paper_int8.h); `--reconstruct OUT --out model.safetensors` turns it
//                 into the FP16/FP32 checkpoint the paper loads.
// Streaming: one tensor at a time; progress on stderr.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "model/checkpoint_spec.h"
#include "model/config.h"
#include "model/weights.h"
#include "quant/paper_int8.h"
#include "quant/quantize_checkpoint.h"
#include "runtime/context.h"
#include "runtime/memory.h"
#include "vggt_edge/error.h"

namespace vge::cli {

namespace {

struct QuantizeArgs {
  std::string weights, out, scheme = "int8", reconstruct, measure, config;
  int64_t group = 64;
  bool no_offset = false, no_mean = false, json = false, quiet = false, overwrite = false;
  int64_t min_params = -1;  // -1: the scheme's default
  quant::PaperInt8Options paper;
  std::string fp32_names;
};

auto progress_printer(const QuantizeArgs& a) {
  const bool show = !a.quiet && !a.json;
  const bool tty = isatty(fileno(stderr));
  return [show, tty](size_t done, size_t total, const std::string& name) {
    if (!show) return;
    const int pct = int(100 * done / total);
    // On a terminal only (a log or a pipe gets the summary alone), and within 80 columns.
    if (!tty) return;
    std::fprintf(stderr, "\r%3d%% %zu/%zu %-50.50s", pct, done, total, name.c_str());
    if (done == total) std::fprintf(stderr, "\n");
  };
}

// Uploads every tensor the model uses from `file` as the model would (GEMM weights through
// Weights::gemm in their GEMM order, the rest as fp32 tensors) and reports the device bytes.
void measure_device_bytes(const QuantizeArgs& a) {
  const model::VggtConfig cfg = a.config.empty() ? model::vggt_1b_config() : model::load_config(a.config);
  model::HeadSet heads = model::HeadSet::all();
  heads.track = false;  // not run by the engine yet
  const auto spec = model::checkpoint_spec(cfg);
  Context ctx;
  model::Weights w(ctx, std::make_shared<io::SafetensorsFile>(a.measure));
  w.set_streaming(false);
  uint64_t gemm_bytes = 0;
  int64_t gemm_weights = 0;
  for (const auto& t : spec.tensors) {
    if (!model::part_requested(t.part, heads) || !w.contains(t.name)) continue;
    const bool gemm = t.kind == model::ParamKind::Weight || t.kind == model::ParamKind::TransposedConv;
    if (gemm && (t.shape.size() == 2 || t.shape.size() == 4)) {
      gemm_bytes += w.gemm(t.name, quant::layout_for(t.name, t.shape)).device_bytes();
      ++gemm_weights;
    } else {
      w.get(t.name);
    }
  }
  const uint64_t total = w.device_bytes();
  if (a.json) {
    std::cout << nlohmann::json{{"file", a.measure}, {"device", ctx.caps().name}, {"weights_device_bytes", total},
                                {"gemm_weights", gemm_weights}, {"gemm_weights_device_bytes", gemm_bytes},
                                {"peak_device_reserved_bytes", ctx.allocator().stats().peak_reserved}}
                     .dump(2)
              << "\n";
    return;
  }
  std::printf("%s on %s: weights take %s on the device (%.3f GB; %lld GEMM weights %.3f GB, the rest %.3f GB)\n",
              a.measure.c_str(), ctx.caps().name.c_str(), format_bytes(total).c_str(), double(total) / 1e9,
              (long long)gemm_weights, double(gemm_bytes) / 1e9, double(total - gemm_bytes) / 1e9);
}

void run_quantize(QuantizeArgs a) {
  if (!a.measure.empty()) {
    measure_device_bytes(a);
    return;
  }
  if (a.out.empty()) throw UsageError("quantize: --out is required");
  if (!a.reconstruct.empty()) {
    quant::reconstruct_paper_int8(a.reconstruct, a.out, a.overwrite);
    if (!a.quiet) std::printf("wrote %s (paper-int8 reconstruction: FP16 for INT8 tensors, FP32 else)\n", a.out.c_str());
    return;
  }
  if (a.weights.empty()) throw UsageError("quantize: --weights is required");
  a.paper.overwrite = a.overwrite;
  if (a.scheme == "paper-int8") {
    if (a.min_params >= 0) a.paper.min_params = a.min_params;
    if (!a.fp32_names.empty()) {
      a.paper.fp32_names.clear();
      for (size_t p = 0; p <= a.fp32_names.size();) {
        const size_t e = std::min(a.fp32_names.find(',', p), a.fp32_names.size());
        if (e > p) a.paper.fp32_names.push_back(a.fp32_names.substr(p, e - p));
        p = e + 1;
      }
    }
    a.paper.progress = progress_printer(a);
    const auto r = quant::quantize_paper_int8(a.weights, a.out, a.paper);
    nlohmann::ordered_json j{{"scheme", "paper-int8"},
                             {"parameters", r.total_params},
                             {"int8_parameters", r.int8_params},
                             {"int8_fraction", double(r.int8_params) / double(r.total_params)},
                             {"fp32_parameters", r.fp32_params},
                             {"tensors", r.tensors},
                             {"int8_tensors", r.int8_tensors},
                             {"disk_bytes", r.disk_bytes},
                             {"disk_mb", double(r.disk_bytes) / 1e6},
                             {"seconds", r.seconds},
                             {"paper", {{"parameters", 1256537516}, {"int8_parameters", 586256384}, {"disk_mb", 4675.19}}}};
    if (a.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("paper-int8 → %s/ (manifest.json + %zu tensor files) in %.1f s\n", a.out.c_str(), r.tensors, r.seconds);
    std::printf("  parameters %lld: INT8 %lld (%.1f%%, %zu tensors), FP32 %lld\n", (long long)r.total_params,
                (long long)r.int8_params, 100.0 * double(r.int8_params) / double(r.total_params), r.int8_tensors,
                (long long)r.fp32_params);
    std::printf("  on disk %.2f MB   (paper, VGGT-1B: 1,256,537,516 parameters, 586,256,384 INT8 ≈ 48%%, 4675.19 MB)\n",
                double(r.disk_bytes) / 1e6);
    return;
  }
  quant::QuantizeOptions o;
  if (a.scheme == "int8") o.scheme = quant::Scheme::Int8;
  else if (a.scheme == "int4") o.scheme = quant::Scheme::Int4;
  else throw UsageError("quantize: --scheme " + a.scheme + ": expected paper-int8, int8 or int4");
  o.overwrite = a.overwrite;
  o.group = a.group;
  o.int4_offset = !a.no_offset;
  o.int8_mean = !a.no_mean;
  if (a.min_params >= 0) o.min_params = a.min_params;
  o.progress = progress_printer(a);
  const auto r = quant::quantize_checkpoint(a.weights, a.out, o);
  nlohmann::ordered_json j{{"scheme", a.scheme},
                           {"group", o.scheme == quant::Scheme::Int4 ? o.group : 0},
                           {"parameters", r.total_params},
                           {"quantized_parameters", r.quantized_params},
                           {"quantized_fraction", double(r.quantized_params) / double(r.total_params)},
                           {"tensors", r.tensors},
                           {"quantized_tensors", r.quantized_tensors},
                           {"source_bytes", r.source_bytes},
                           {"output_bytes", r.output_bytes},
                           {"seconds", r.seconds}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s → %s in %.1f s\n", a.scheme.c_str(), a.out.c_str(), r.seconds);
  std::printf("  parameters %lld: quantised %lld (%.2f%%, %zu of %zu tensors)\n", (long long)r.total_params,
              (long long)r.quantized_params, 100.0 * double(r.quantized_params) / double(r.total_params),
              r.quantized_tensors, r.tensors);
  std::printf("  file %s (%.3f GB; source %.3f GB)\n", format_bytes(r.output_bytes).c_str(), double(r.output_bytes) / 1e9,
              double(r.source_bytes) / 1e9);
}

}  // namespace

void add_quantize_command(CLI::App& app) {
  auto a = std::make_shared<QuantizeArgs>();
  auto* c = app.add_subcommand("quantize", "Quantise a checkpoint: int8 / int4 (one file, kept quantised on the device) "
                                           "or the paper's INT8 scheme (per-tensor files + manifest)");
  c->add_option("--weights", a->weights, "source checkpoint (.safetensors)");
  c->add_option("--out", a->out, "output file (int8, int4, --reconstruct) or folder (paper-int8)");
  c->add_option("--scheme", a->scheme, "paper-int8, int8 or int4")->check(CLI::IsMember({"paper-int8", "int8", "int4"}));
  c->add_option("--group", a->group, "int4: group size along K")->check(CLI::IsMember({32, 64, 128}));
  c->add_flag("--no-offset", a->no_offset, "int4: symmetric groups (scale only, no offset)");
  c->add_flag("--no-mean", a->no_mean, "int8: no per-channel means (pure symmetric per-channel scales)");
  c->add_option("--min-params", a->min_params,
                "weights with fewer values stay FP32 (int8/int4 default 16384; paper-int8 default 1048576)");
  c->add_option("--fp32-names", a->fp32_names,
                "paper-int8: comma-separated name substrings kept FP32 "
                "(default patch_embed,pos_embed,norm,depth_head,camera_head,bias,token)");
  c->add_option("--min-variance", a->paper.min_variance, "paper-int8: quantise only tensors with at least this variance");
  c->add_option("--outlier-sigma", a->paper.outlier_sigma, "paper-int8: a value beyond this many σ is an outlier");
  c->add_option("--max-outlier-ratio", a->paper.max_outlier_ratio, "paper-int8: keep FP32 above this outlier fraction");
  c->add_option("--mean-threshold", a->paper.mean_threshold,
                "paper-int8: subtract a mean when it removes at least this fraction of E[W²]");
  c->add_flag("--per-tensor-scale", a->paper.per_tensor_scale, "paper-int8: one scale per tensor instead of per channel");
  c->add_option("--reconstruct", a->reconstruct, "paper-int8 folder to turn into an FP16/FP32 checkpoint at --out");
  c->add_option("--measure", a->measure,
                "instead of quantising: load this checkpoint (fp32 or quantised) onto the device as the model does "
                "and report the device bytes of its weights");
  c->add_option("--config", a->config, "--measure: model config.json (default VGGT-1B)");
  c->add_flag("--overwrite", a->overwrite, "replace an existing --out (never the input)");
  c->add_flag("--json", a->json, "machine-readable summary");
  c->add_flag("--quiet", a->quiet, "no progress");
  c->callback([a] { run_quantize(*a); });
}

}  // namespace vge::cli
