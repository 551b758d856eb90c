// `vggt-edge quantize --weights IN --out OUT --scheme paper-int8|int8|int8g|int4 [--group 64]`:
//   int8 / int8g / int4   ONE safetensors file the engine loads directly, weights staying quantised on
//                 the device (quant/quantized_file.h; quant/quantize_checkpoint.h)
//   auto          per-weight precision (fp16 / int8 / int8g / int4) within --budget-gb, chosen from
//                 the sensitivity table (quant/auto_scheme.h) that
//                 `quantize --measure-sensitivity --weights IN [--calibration DIR]` writes next to IN
//                 (pipeline/sensitivity.h: one forward per group and precision on a few frames)
//   paper-int8    the paper's scheme: OUT is a folder of per-tensor files + manifest.json
//                 (quant/paper_int8.h); `--reconstruct OUT --out model.safetensors` turns it
//                 into the FP16/FP32 checkpoint the paper loads.
// Streaming: one tensor at a time; progress on stderr.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "io/safetensors.h"
#include "model/checkpoint_spec.h"
#include "model/config.h"
#include "model/weights.h"
#include "pipeline/sensitivity.h"
#include "quant/auto_scheme.h"
#include "quant/paper_int8.h"
#include "quant/quantize_checkpoint.h"
#include "runtime/context.h"
#include "runtime/memory.h"
#include "vggt_edge/error.h"

namespace vge::cli {

namespace {

struct QuantizeArgs {
  std::string weights, out, scheme = "int8", reconstruct, measure, config;
  int64_t group = 64, group8 = 128;
  bool no_offset = false, no_mean = false, json = false, quiet = false, overwrite = false;
  int64_t min_params = -1;  // -1: the scheme's default
  quant::PaperInt8Options paper;
  std::string fp32_names;
  // --measure-sensitivity / --scheme auto
  bool measure_sensitivity = false;
  std::string calibration, sensitivity;  // empty: the shipped frames; <weights>.sensitivity.json
  int64_t calibration_frames = 2, blocks_per_group = 4;
  std::string groups;  // --groups: re-measure only these (comma-separated name pieces) into the existing table
  int calibration_size = 224;
  double budget_gb = 0;
};

namespace fs = std::filesystem;

// `calibration_frames` frames spread evenly over a folder's images (a TUM/ETH3D folder: its
// rgb/), or the one image given.
std::vector<fs::path> pick_calibration_frames(const QuantizeArgs& a) {
  fs::path dir = a.calibration.empty() ? default_demo_data() : fs::path(a.calibration);
  if (!fs::exists(dir)) throw Error(dir.string() + ": no such calibration folder or image");
  if (!fs::is_directory(dir)) return {dir};
  if (fs::is_directory(dir / "rgb")) dir /= "rgb";
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) all.push_back(e.path());
  }
  std::sort(all.begin(), all.end());
  if (all.empty()) throw Error(dir.string() + ": no .png / .jpg frames for the calibration");
  const size_t n = std::min(all.size(), size_t(std::max<int64_t>(1, a.calibration_frames)));
  std::vector<fs::path> out;
  for (size_t i = 0; i < n; ++i) out.push_back(all[i * all.size() / n]);
  return out;
}

quant::QuantizeOptions base_options(const QuantizeArgs& a) {
  quant::QuantizeOptions o;
  o.overwrite = a.overwrite;
  o.group = a.group;
  o.group8 = a.group8;
  o.int4_offset = !a.no_offset;
  o.int8_mean = !a.no_mean;
  if (a.min_params >= 0) o.min_params = a.min_params;
  return o;
}

void run_measure_sensitivity(const QuantizeArgs& a) {
  if (a.weights.empty()) throw UsageError("quantize --measure-sensitivity: --weights is required");
  pipeline::SensitivityOptions s;
  s.weights = a.weights;
  s.config = a.config;
  s.frames = pick_calibration_frames(a);
  s.target_size = a.calibration_size;
  s.blocks_per_group = a.blocks_per_group;
  s.quant = base_options(a);
  const bool show = !a.quiet && !a.json;
  s.progress = [show](size_t done, size_t total, const std::string& what) {
    if (show) std::fprintf(stderr, "[%zu/%zu] %s\n", done, total, what.c_str());
  };
  const fs::path out = a.sensitivity.empty() ? quant::sensitivity_path(a.weights) : fs::path(a.sensitivity);
  std::optional<quant::SensitivityTable> existing;
  if (!a.groups.empty()) {
    std::stringstream list(a.groups);
    for (std::string g; std::getline(list, g, ',');)
      if (!g.empty()) s.only.push_back(g);
    if (s.only.empty()) throw UsageError("--groups '" + a.groups + "': no group names");
    existing = quant::read_sensitivity(out, a.weights);  // the table the groups are merged into
    s.update = &*existing;
  }
  const quant::SensitivityTable t = pipeline::measure_sensitivity(s);
  quant::write_sensitivity(t, out, a.overwrite || existing.has_value());
  if (a.json) {
    std::cout << nlohmann::ordered_json{{"table", out.string()}, {"groups", t.groups.size()},
                                        {"calibration", t.calibration}, {"seconds", t.seconds}}
                     .dump(2)
              << "\n";
    return;
  }
  if (existing) {
    size_t again = 0;  // the groups measure_sensitivity re-measured: they carry the new calibration
    std::string at;
    for (const auto& g : t.groups)
      if (pipeline::measures(s, g.name)) ++again, at = g.calibration;
    std::printf("sensitivity of %zu groups re-measured (%s), merged into %s (the others: %s)\n", again, at.c_str(),
                out.c_str(), t.calibration.c_str());
    return;
  }
  std::printf("sensitivity of %zu groups (%s) in %.1f s -> %s\n", t.groups.size(), t.calibration.c_str(), t.seconds,
              out.c_str());
}

// --scheme auto: the plan from the sensitivity table within --budget-gb (into o.plan).
nlohmann::ordered_json plan_auto(const QuantizeArgs& a, quant::QuantizeOptions& o) {
  if (a.budget_gb <= 0) throw UsageError("quantize --scheme auto: --budget-gb B (> 0) is required");
  const fs::path table_path = a.sensitivity.empty() ? quant::sensitivity_path(a.weights) : fs::path(a.sensitivity);
  const quant::SensitivityTable t = quant::read_sensitivity(table_path, a.weights);
  // The table's measurements hold for the group sizes and variants they were made with.
  if (t.group != o.group || t.group8 != o.group8 || t.int8_mean != o.int8_mean || t.int4_offset != o.int4_offset)
    throw UsageError("quantize --scheme auto: " + table_path.string() + " was measured with --group " +
                     std::to_string(t.group) + " --group8 " + std::to_string(t.group8) + (t.int8_mean ? "" : " --no-mean") +
                     (t.int4_offset ? "" : " --no-offset") + ": give the same options (or measure again)");
  io::SafetensorsFile src(a.weights);
  std::vector<io::TensorDecl> source;
  for (const auto& name : src.names()) {
    const auto& info = src.info(name);
    source.push_back({name, info.dtype.value_or(DType::F32), info.shape});
  }
  // The header (names, shapes, layouts, reasons) comes on top of the tensors: generously 1 KB per
  // quantisable weight (its parts, layout and reason) and 200 bytes per other tensor.
  uint64_t header_allowance = 4096;
  for (const auto& d : source) header_allowance += quant::quantizes(d.name, d.shape, o) ? 1024 : 200;
  const uint64_t budget = uint64_t(a.budget_gb * 1e9);
  if (budget <= header_allowance) throw UsageError("quantize --scheme auto: --budget-gb is too small");
  const quant::AutoPlan plan = quant::choose_auto_plan(t, source, o, budget - header_allowance);
  o.plan = plan.plan;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [sc, n] : plan.params) params[quant::scheme_name(sc)] = n;
  return {{"sensitivity", table_path.string()},
          {"budget_bytes", budget},
          {"planned_tensor_bytes", plan.tensor_bytes},
          {"predicted_score", plan.predicted_score},
          {"parameters_per_precision", params}};
}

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
  if (!a.groups.empty() && !a.measure_sensitivity) throw UsageError("--groups goes with --measure-sensitivity");
  if (a.measure_sensitivity) {
    run_measure_sensitivity(a);
    return;
  }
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
  quant::QuantizeOptions o = base_options(a);
  nlohmann::ordered_json plan_json;
  if (a.scheme == "int8") o.scheme = quant::Scheme::Int8;
  else if (a.scheme == "int4") o.scheme = quant::Scheme::Int4;
  else if (a.scheme == "int8g") o.scheme = quant::Scheme::Int8Group;
  else if (a.scheme == "auto") plan_json = plan_auto(a, o);
  else throw UsageError("quantize: --scheme " + a.scheme + ": expected paper-int8, int8, int8g, int4 or auto");
  o.progress = progress_printer(a);
  const auto r = quant::quantize_checkpoint(a.weights, a.out, o);
  nlohmann::ordered_json j{{"scheme", a.scheme},
                           {"group", o.scheme == quant::Scheme::Int4        ? o.group
                                     : o.scheme == quant::Scheme::Int8Group ? o.group8
                                                                            : 0},
                           {"parameters", r.total_params},
                           {"quantized_parameters", r.quantized_params},
                           {"quantized_fraction", double(r.quantized_params) / double(r.total_params)},
                           {"tensors", r.tensors},
                           {"quantized_tensors", r.quantized_tensors},
                           {"source_bytes", r.source_bytes},
                           {"output_bytes", r.output_bytes},
                           {"seconds", r.seconds}};
  if (!plan_json.empty()) j["auto"] = plan_json;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s → %s in %.1f s\n", a.scheme.c_str(), a.out.c_str(), r.seconds);
  if (!plan_json.empty())
    std::printf("  auto: parameters per precision %s, predicted score %.3g (sum of 1-corr)\n",
                plan_json["parameters_per_precision"].dump().c_str(), plan_json["predicted_score"].get<double>());
  std::printf("  parameters %lld: quantised %lld (%.2f%%, %zu of %zu tensors)\n", (long long)r.total_params,
              (long long)r.quantized_params, 100.0 * double(r.quantized_params) / double(r.total_params),
              r.quantized_tensors, r.tensors);
  std::printf("  file %s (%.3f GB; source %.3f GB)\n", format_bytes(r.output_bytes).c_str(), double(r.output_bytes) / 1e9,
              double(r.source_bytes) / 1e9);
}

}  // namespace

void add_quantize_command(CLI::App& app) {
  auto a = std::make_shared<QuantizeArgs>();
  auto* c = app.add_subcommand("quantize", "Quantise a checkpoint: int8 / int8g / int4 / auto (one file, kept quantised on the "
                                           "device) or the paper's INT8 scheme (per-tensor files + manifest)");
  c->add_option("--weights", a->weights, "source checkpoint (.safetensors)");
  c->add_option("--out", a->out, "output file (int8, int8g, int4, auto, --reconstruct) or folder (paper-int8)");
  c->add_option("--scheme", a->scheme,
                "paper-int8, int8 (a scale per channel), int8g (a scale per --group8 along K), int4, or auto "
                "(per weight, from the sensitivity table, within --budget-gb)")
      ->check(CLI::IsMember({"paper-int8", "int8", "int8g", "int4", "auto"}));
  c->add_option("--budget-gb", a->budget_gb, "auto: the output file's size limit in GB (1e9 bytes)");
  c->add_flag("--measure-sensitivity", a->measure_sensitivity,
              "instead of quantising: run the model with each group of weights alone in int4 / int8 / int8g and "
              "write the output errors to --sensitivity (what --scheme auto reads)");
  c->add_option("--sensitivity", a->sensitivity, "the sensitivity table (default: <weights>.sensitivity.json)");
  c->add_option("--calibration", a->calibration,
                "--measure-sensitivity: a folder of frames (or one image); default the shipped data/demo frames");
  c->add_option("--calibration-frames", a->calibration_frames, "--measure-sensitivity: frames used (default 2)")
      ->check(CLI::Range(1, 64));
  c->add_option("--calibration-size", a->calibration_size, "--measure-sensitivity: image size (default 224)")
      ->check(CLI::Range(28, 1036));
  c->add_option("--groups", a->groups,
                "--measure-sensitivity: re-measure only the groups whose names contain one of these (comma-separated, "
                "e.g. camera_head at --calibration-size 518) and merge them into the existing table");
  c->add_option("--blocks-per-group", a->blocks_per_group,
                "--measure-sensitivity: stack blocks measured together (default 4; 1: every block alone)")
      ->check(CLI::Range(1, 64));
  c->add_option("--group", a->group, "int4: group size along K")->check(CLI::IsMember({32, 64, 128}));
  c->add_option("--group8", a->group8, "int8g: group size along K (default 128)")->check(CLI::IsMember({32, 64, 128, 256}));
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
  c->add_option("--config", a->config, "--measure, --measure-sensitivity: model config.json (default VGGT-1B)");
  c->add_flag("--overwrite", a->overwrite, "replace an existing --out (never the input)");
  c->add_flag("--json", a->json, "machine-readable summary");
  c->add_flag("-q,--quiet", a->quiet, "no progress");
  c->callback([a] { run_quantize(*a); });
}

}  // namespace vge::cli
