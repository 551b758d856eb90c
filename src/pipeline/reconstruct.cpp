#include "pipeline/reconstruct.h"

#include <sys/resource.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>

#include "io/atomic_file.h"
#include "io/output_rule.h"
#include "io/staged_output_dir.h"
#include "model/residency.h"
#include "model/residency_json.h"
#include "pipeline/depth_exports.h"
#include "pipeline/first_run_shaders.h"
#include "pipeline/ground_truth_eval.h"
#include "pipeline/vggt_run.h"
#include "runtime/context.h"
#include "vggt_edge/interrupt.h"
#include "vggt_edge/version.h"

namespace vge::pipeline {

namespace fs = std::filesystem;
using io::StagedOutputDir;

namespace {

using Clock = std::chrono::steady_clock;

// Stage timing and the front end's begin/end notices in one place.
class StageClock {
 public:
  explicit StageClock(const ReconstructCallbacks& cb) : cb_(cb) {}
  void begin(const std::string& stage) {
    throw_if_stopped("reconstruct, before " + stage);  // between stages: a safe point
    stage_ = stage;
    t0_ = Clock::now();
    if (cb_.stage_begin) cb_.stage_begin(stage);
  }
  double end(const std::string& summary) {
    const double s = std::chrono::duration<double>(Clock::now() - t0_).count();
    timings_[stage_] = s;
    if (cb_.stage_end) cb_.stage_end(stage_, s, summary);
    return s;
  }
  nlohmann::json& timings() { return timings_; }

 private:
  const ReconstructCallbacks& cb_;
  std::string stage_;
  Clock::time_point t0_;
  nlohmann::json timings_ = nlohmann::json::object();
};

uint64_t peak_host_rss_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;  // Linux reports KiB
}

std::string resolutions_text(const std::map<std::pair<int, int>, int64_t>& res) {
  std::string s;
  for (const auto& [wh, n] : res)
    s += (s.empty() ? "" : ", ") + std::to_string(wh.first) + "x" + std::to_string(wh.second) + " (" + std::to_string(n) + ")";
  return s;
}

}  // namespace

void validate_options(const ReconstructOptions& o) {
  std::error_code ec;
  if (!fs::exists(o.input, ec)) throw Error(o.input.string() + ": no such file or folder");
  if (o.target_size < 14 || o.target_size % 14)
    throw UsageError("--target-size " + std::to_string(o.target_size) + ": must be a positive multiple of 14 (the patch size)");
  if (o.heads.track && o.track_points < 1)
    throw UsageError("--track-points " + std::to_string(o.track_points) + ": must be at least 1");
  if (!o.heads.camera) throw UsageError("--heads " + o.heads.to_string() + ": reconstruct needs the camera head (cameras, trajectory)");
  if (o.cloud.source == PointSource::DepthUnprojection && !o.heads.depth)
    throw UsageError("--heads " + o.heads.to_string() + ": points from depth need the depth head (or --points-from points)");
  if (o.cloud.source == PointSource::PointHead && !o.heads.point)
    throw UsageError("--heads " + o.heads.to_string() + ": --points-from points needs the point head");
  if (!(o.cloud.percentile >= 0 && o.cloud.percentile <= 100))
    throw UsageError("--conf-percentile " + std::to_string(o.cloud.percentile) + ": must be in [0, 100]");
  if (o.residency != "auto" && o.residency != "stream" && o.residency != "resident")
    throw UsageError("--weights-residency " + o.residency + ": auto, stream or resident");
  check_strategy(o.frames.strategy);
  if (o.frames.strategy != "all" && o.frames.frames < 1)
    throw UsageError("--frames " + std::to_string(o.frames.frames) + ": must be at least 1");
}

namespace {

// The stages after the output folder exists (reconstruct() below maps their file errors).
ReconstructResult run_stages(const ReconstructOptions& o, const ReconstructCallbacks& cb, Context* ctx_in,
                             StagedOutputDir& dir, StageClock& clock, Clock::time_point t_start) {
  nlohmann::json warnings = nlohmann::json::array();
  const io::WarningSink warn = [&](const std::string& w) {
    warnings.push_back(w);
    if (cb.warn) cb.warn(w);
  };
  const fs::path& stage_dir = dir.staging();
  const auto [cfg, file] = open_checkpoint(o.weights, o.config, o.heads);
  std::unique_ptr<Context> owned;
  if (!ctx_in) owned = std::make_unique<Context>();
  Context& ctx = ctx_in ? *ctx_in : *owned;
  clock.end(cfg.name + " checkpoint ok, device " + ctx.caps().name);

  // New pipelines are compiled at first use (seconds each on lavapipe): say so while it happens,
  // from the selection's embedding and k-center kernels on.
  FirstRunShaders first_run(ctx);
  auto compiling = [&] { return first_run.progress_note(); };

  clock.begin("select");
  FrameChoiceOptions fo = o.frames;
  fo.input = o.input;
  const auto progress_select = [&](int64_t n) {
    if (cb.progress) cb.progress("select", "embedded " + std::to_string(n) + " frames" + compiling());
  };
  const FrameChoice choice = choose_frames(fo, &ctx, stage_dir / "images", progress_select, warn);
  clock.end(std::to_string(choice.frames.size()) + " of " + std::to_string(choice.n) + " frames (" + o.frames.strategy + ")");

  clock.begin("preprocess");
  std::vector<fs::path> paths;
  for (const auto& f : choice.frames) paths.push_back(f.image);
  const io::ImageBatch batch = io::load_and_preprocess_images(paths, o.mode, o.target_size);
  // Crop mode keeps each image's aspect: frames of other shapes are padded to the largest.
  std::map<std::pair<int, int>, int64_t> shapes;
  for (const auto& t : batch.transforms)
    if (o.mode == io::PreprocessMode::Crop) ++shapes[{t.resized_width, std::min(t.resized_height, o.target_size)}];
  if (shapes.size() > 1)
    warn("the chosen frames differ in shape (model sizes " + resolutions_text(shapes) + "): padded (white) to " +
         std::to_string(batch.W) + "x" + std::to_string(batch.H) + " as the official preprocessing does");
  clock.end(std::to_string(batch.S) + " x " + std::to_string(batch.W) + "x" + std::to_string(batch.H));

  clock.begin("inference");
  model::VggtOutputs out;
  bool streamed = false;
  model::ResidencyDecision residency;
  {
    model::Weights weights(ctx, file);
    // auto: resident only when the weights and this batch's activations fit (a memory-only dry run).
    residency = model::apply_residency(o.residency, weights, cfg, o.heads, batch.S, batch.H, batch.W, o.track_points);
    if (cb.progress) cb.progress("inference", "weights " + residency.reason + compiling());
    streamed = weights.streaming();
    ctx.allocator().reset_peak();  // after the dry run: the report's peak is the real run's
    const model::Progress progress = [&](const std::string& stage, int64_t done, int64_t total) {
      if (cb.progress) cb.progress("inference", stage + " " + std::to_string(done) + "/" + std::to_string(total) + compiling());
    };
    // Track queries: a grid over the part of frame 0 that shows the image (not the padding).
    model::QueryPoints queries;
    if (o.heads.track) {
      const PixelRect r = content_rect(batch.transforms.at(0), batch.H, batch.W);
      queries = model::grid_query_points(o.track_points, r.x1 - r.x0, r.y1 - r.y0);
      for (size_t i = 0; i < queries.xy.size(); i += 2) {
        queries.xy[i] += float(r.x0);
        queries.xy[i + 1] += float(r.y0);
      }
    }
    out = run_vggt(weights, cfg, o.heads, batch, progress, o.heads.track ? &queries : nullptr);
  }
  const auto mem = ctx.allocator().stats();
  clock.end("weights " + residency.reason);
  nlohmann::json model_stages = nlohmann::json::object();
  for (const auto& [name, s] : out.stage_seconds) model_stages[name] = s;

  clock.begin("export");
  const auto geometry = frame_geometry(out, batch, choice.frames);
  ExportSummary ex = write_scene(stage_dir, out, batch, geometry, o.cloud, o.colmap, warn);
  clock.end(std::to_string(ex.cloud.kept) + " points of " + std::to_string(ex.cloud.candidates));

  nlohmann::json eval_summary;
  std::optional<double> metres_per_unit;  // the Sim(3) scale to ground truth: metric depth
  if (const auto root = ground_truth_root(o.input)) {
    clock.begin("eval");
    const auto ej = evaluate_against_ground_truth(*root, choice.frames, geometry, stage_dir, ex.files, warn);
    eval_summary = {{"frames_with_ground_truth", ej["frames_with_ground_truth"]}, {"ate_rmse", nullptr}};
    if (!ej["ate"].is_null()) eval_summary["ate_rmse"] = ej["ate"]["rmse"];
    if (ej.contains("alignment")) metres_per_unit = ej["alignment"]["scale"].get<double>();
    clock.end(ej["ate"].is_null() ? std::string("no ATE") : "ATE RMSE " + std::to_string(ej["ate"]["rmse"].get<double>()) + " (ground-truth units)");
  }

  clock.begin("depth");
  const DepthExportSummary depth = write_depth_exports(stage_dir, out, geometry, metres_per_unit);
  ex.files.insert(ex.files.end(), depth.files.begin(), depth.files.end());
  for (size_t i = 0; i < depth.frames.size(); ++i) ex.frames[i]["depth"] = depth.frames[i];
  clock.end(metres_per_unit ? "metric (Sim(3) scale " + std::to_string(*metres_per_unit) + ")" : "up to scale");

  io::write_file_atomic(stage_dir / "selection.json", choice.selection.dump(2) + "\n", false);
  ex.files.push_back("selection.json");
  if (fs::exists(stage_dir / "images")) ex.files.push_back("images/");

  if (o.view) {
    clock.begin("view");
    // From the files just written, as `vggt-edge view DIR` would: one way to make the page.
    view::ViewOptions vo = *o.view;
    vo.overwrite = false;  // the staging folder is new
    vo.title = dir.final_path().filename().string();  // not the staging folder's DIR.partial-<pid>
    const auto page = view::write_view_page(stage_dir, vo, warn);
    ex.files.push_back("view.html");
    clock.end(std::to_string(page.points_in_page) + " points, " + std::to_string(page.bytes / 1000000) + " MB");
  }

  nlohmann::json timings = clock.timings();
  timings["select_embed"] = choice.embed_seconds;
  timings["select_strategy"] = choice.select_seconds;
  timings["model"] = model_stages;
  timings["total"] = std::chrono::duration<double>(Clock::now() - t_start).count();
  const auto& caps = ctx.caps();
  ex.files.push_back("report.json");
  nlohmann::json report{
      {"producer", "vggt-edge reconstruct"},
      {"version", VGGT_EDGE_VERSION_STRING},
      {"input", o.input.string()},
      {"out", dir.final_path().string()},
      {"device", {{"name", caps.name}, {"type", caps.type}, {"driver", caps.driver_name + " " + caps.driver_info}}},
      {"weights", {{"path", o.weights.string()}, {"found_by", o.weights_source}, {"streamed", streamed},
                   {"residency", model::residency_json(o.residency, residency)}}},
      {"config", {{"name", cfg.name}, {"file", o.config.string()}, {"heads", o.heads.to_string()},
                  {"layer_storage", dtype_name(out.layer_storage)}}},
      {"selection", {{"strategy", o.frames.strategy}, {"k", choice.frames.size()}, {"n", choice.n},
                     {"source", choice.source_kind}, {"skipped_frames", choice.skipped}}},
      {"preprocess", {{"mode", o.mode == io::PreprocessMode::Crop ? "crop" : "pad"}, {"target_size", o.target_size},
                      {"width", batch.W}, {"height", batch.H}}},
      {"points", {{"from", point_source_name(o.cloud.source)},
                  {"filter", o.cloud.threshold >= 0 ? nlohmann::json{{"threshold", o.cloud.threshold}}
                                                    : nlohmann::json{{"drop_percent", o.cloud.percentile}}},
                  {"confidence_threshold", ex.cloud.threshold},
                  {"candidates", ex.cloud.candidates},
                  {"kept", ex.cloud.kept},
                  {"colmap_points", ex.colmap_points}}},
      {"colmap", ex.colmap},
      {"frames", ex.frames},
      {"timings_s", timings},
      {"memory", {{"peak_device_bytes", mem.peak_in_use}, {"peak_device_reserved_bytes", mem.peak_reserved},
                  {"peak_host_rss_bytes", peak_host_rss_bytes()}}},
      // Pipelines this device had not compiled in an earlier run (pipeline/first_run_shaders.h):
      // on lavapipe each costs seconds of LLVM compilation inside the inference time.
      {"shaders", first_run.report()},
      {"files", ex.files},
      {"warnings", warnings},
  };
  if (!eval_summary.is_null()) report["eval"] = eval_summary;
  // Last: report.json is the marker of a finished output folder (StagedOutputDir).
  io::write_file_atomic(stage_dir / "report.json", report.dump(2) + "\n", false);
  dir.commit();
  first_run.save();  // only a complete run vouches for its pipelines
  return {dir.final_path(), report};
}

}  // namespace

ReconstructResult reconstruct(const ReconstructOptions& o, const ReconstructCallbacks& cb, Context* ctx) {
  const auto t_start = Clock::now();
  validate_options(o);
  StageClock clock(cb);
  clock.begin("checks");
  for (const auto& in : {o.input, o.weights, o.config}) io::note_input(in);
  // First, so an unwritable or occupied --out fails before any work.
  StagedOutputDir dir(o.out, o.overwrite, "report.json");
  try {
    return run_stages(o, cb, ctx, dir, clock, t_start);
  } catch (const io::IoError& e) {
    // A full disk, a quota: name the folder the user asked for, not the staging one.
    throw io::IoError(dir.explain_failure(e.what()));
  }
}

}  // namespace vge::pipeline
