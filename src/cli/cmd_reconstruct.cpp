// `vggt-edge reconstruct INPUT [--weights W] [--frames K] [--select S] [--mode crop|pad]
//  [--heads ...] [--conf-percentile P | --conf-threshold T] [--out DIR] [--overwrite] [--json]`:
// frames in, a point cloud, cameras and depth out (pipeline/reconstruct.h does the work;
// this file is the command line and the terminal output).
#include <sys/ioctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "pipeline/reconstruct.h"
#include "pipeline/weights_locator.h"
#include "select/embedder.h"

namespace vge::cli {

namespace {

struct ReconstructArgs {
  std::string input, weights, config, out = "reconstruction", select = "kcenter", mode = "crop";
  std::string heads = "camera,depth,point", points_from = "depth", residency = "auto";
  std::string embedding = "dino", pooling = "cls", metric = "path", colmap_format = "text";
  int embed_res = 224;
  double fps = 0;
  int64_t frames = 8, stride = 1, track_points = 256, view_max_points = int64_t(view::kDefaultMaxPoints);
  uint64_t seed = 0;
  int target_size = 518;
  double conf_percentile = 50, conf_threshold = -1;
  bool overwrite = false, json = false, quiet = false, strict = false, frames_given = false, view = false;
  bool colmap_shared = false;
};

constexpr const char* kFooter = R"(
INPUT: an image folder (natural sort; an images/ subfolder when the folder has none), a TUM/ETH3D
folder (rgb.txt; with groundtruth.txt the run is also evaluated), a video, or a .txt list of images.
Images may be grayscale, 16-bit or have alpha (composited on white) and differ in size (padded).
Unreadable frames are skipped with a warning (--strict: an error).

Weights: --weights, else $VGGT_EDGE_WEIGHTS, else $XDG_CACHE_HOME/vggt-edge/model.safetensors
(~/.cache/vggt-edge/model.safetensors). Without any, the error says how to get them.

DIR receives: points.ply, colmap/{cameras,images,points3D}.txt (or .bin: --colmap-format) with 2D
observations for bundle adjustment (`colmap bundle_adjuster --input_path DIR/colmap --output_path OUT`),
trajectory.tum, depth/<frame>_depth_up_to_scale.{pfm,png}, _confidence.pfm, colour previews
_depth_preview.png and _confidence_preview.png and a .json sidecar per frame, selection.json,
report.json; with --heads ...,track also tracks.csv (and colmap/'s observations come from it); with
ground truth also eval.json, trajectory_plot.png, groundtruth.tum and metric depth
(<frame>_depth_metric.pfm, _depth_metric_mm.png: depth times the Sim(3) scale); with --view also
view.html (the page of `vggt-edge view DIR`). It is written as DIR.partial-<pid> and renamed when
complete; an existing DIR is refused unless --overwrite (and replaced only if it is a vggt-edge
output).)";

std::string heads_default_note() { return "camera,depth,point (the default), track (adds tracks.csv)"; }

// One line per finished stage, folded at spaces to the terminal's width (a long summary such
// as the weights' residency reason would otherwise wrap into debris).
void print_tty_stage(const std::string& stage, double seconds, const std::string& summary) {
  winsize ws{};
  const size_t columns = ::ioctl(fileno(stderr), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 40 ? ws.ws_col : 80;
  constexpr size_t kIndent = 22;  // "%-10s %7.1f s  "
  std::string folded, line;
  std::istringstream words(summary);
  for (std::string w; words >> w;) {
    if (!line.empty() && kIndent + line.size() + 1 + w.size() > columns) {
      folded += line + "\n" + std::string(kIndent, ' ');
      line.clear();
    }
    line += (line.empty() ? "" : " ") + w;
  }
  folded += line;
  std::fprintf(stderr, "\r\033[K%-10s %7.1f s  %s\n", stage.c_str(), seconds, folded.c_str());
}

void run(const ReconstructArgs& a) {
  // A write beyond the file-size limit (ulimit -f) must fail as an error that cleans up,
  // not kill the process with SIGXFSZ and leave the staging folder behind.
  std::signal(SIGXFSZ, SIG_IGN);
  pipeline::ReconstructOptions o;
  o.input = a.input;
  o.out = a.out;
  o.config = a.config;
  o.frames.strategy = a.select;
  o.frames.metric = select::parse_metric(a.metric);
  o.frames.frames = a.frames;
  o.frames.frames_given = a.frames_given;
  o.frames.seed = a.seed;
  o.frames.stride = a.stride;
  o.frames.fps = a.fps;
  o.frames.strict = a.strict;
  if (a.embedding != "dino" && a.embedding != "weightfree")
    throw UsageError("--embedding " + a.embedding + ": expected dino or weightfree");
  o.frames.embedder.pooling = select::parse_pooling(a.pooling);
  o.frames.embedder.resolution = a.embed_res;
  o.frames.embedder.config = a.config;
  o.mode = io::parse_preprocess_mode(a.mode);
  o.target_size = a.target_size;
  o.heads = model::parse_heads(a.heads);
  o.cloud.source = pipeline::parse_point_source(a.points_from);
  o.cloud.percentile = a.conf_percentile;
  o.cloud.threshold = a.conf_threshold;
  o.residency = a.residency;
  o.colmap = {io::parse_colmap_format(a.colmap_format), a.colmap_shared};
  o.track_points = a.track_points;
  o.overwrite = a.overwrite;
  if (a.view) {
    if (a.view_max_points < 1) throw UsageError("--view-max-points " + std::to_string(a.view_max_points) + ": must be at least 1");
    o.view = view::ViewOptions{};
    o.view->max_points = size_t(a.view_max_points);
  }
  pipeline::validate_options(o);  // usage mistakes before looking for weights
  const auto w = pipeline::require_weights(a.weights);
  o.weights = w.path;
  o.weights_source = w.source;
  if (a.embedding == "dino") o.frames.embedder.weights = w.path;  // selection on the checkpoint's own DINOv2

  const bool tty = !a.quiet && !a.json && isatty(fileno(stderr));
  pipeline::ReconstructCallbacks cb;
  cb.warn = [](const std::string& m) { std::fprintf(stderr, "\r\033[Kvggt-edge: warning: %s\n", m.c_str()); };
  if (!isatty(fileno(stderr))) cb.warn = [](const std::string& m) { std::fprintf(stderr, "vggt-edge: warning: %s\n", m.c_str()); };
  if (tty) {
    cb.stage_begin = [](const std::string& stage) { std::fprintf(stderr, "%-10s ...", stage.c_str()); };
    cb.progress = [](const std::string& stage, const std::string& p) {
      std::fprintf(stderr, "\r\033[K%-10s ... %s", stage.c_str(), p.c_str());
    };
    cb.stage_end = print_tty_stage;
  }
  const auto r = pipeline::reconstruct(o, cb);
  const auto& rep = r.report;
  if (a.json) {
    nlohmann::json s{{"out", r.out.string()},
                     {"frames", rep["selection"]["k"]},
                     {"of", rep["selection"]["n"]},
                     {"device", rep["device"]["name"]},
                     {"points", rep["points"]["kept"]},
                     {"files", rep["files"]},
                     {"timings_s", rep["timings_s"]},
                     {"memory", rep["memory"]},
                     {"warnings", rep["warnings"]}};
    if (rep.contains("eval")) s["eval"] = rep["eval"];
    std::cout << s.dump(2) << "\n";
    return;
  }
  if (a.quiet) return;
  std::printf("wrote %s: %lld of %lld frames, %lld points, %.1f s on %s\n", r.out.c_str(),
              (long long)rep["selection"]["k"].get<int64_t>(), (long long)rep["selection"]["n"].get<int64_t>(),
              (long long)rep["points"]["kept"].get<int64_t>(), rep["timings_s"]["total"].get<double>(),
              rep["device"]["name"].get<std::string>().c_str());
  if (rep.contains("eval") && !rep["eval"]["ate_rmse"].is_null())
    std::printf("  ATE (Sim(3)) RMSE %.4f over %lld frames with ground truth: eval.json, trajectory_plot.png\n",
                rep["eval"]["ate_rmse"].get<double>(), (long long)rep["eval"]["frames_with_ground_truth"].get<int64_t>());
}

}  // namespace

void add_reconstruct_command(CLI::App& app) {
  auto a = std::make_shared<ReconstructArgs>();
  auto* cmd = app.add_subcommand("reconstruct", "Frames -> selection -> VGGT -> point cloud, cameras, depth (+ ATE)");
  cmd->footer(kFooter);
  cmd->add_option("input", a->input, "image folder, TUM/ETH3D folder or rgb.txt, video, or .txt list of images")->required();
  cmd->add_option("--weights", a->weights, "checkpoint .safetensors (default: $VGGT_EDGE_WEIGHTS, then the cache path)");
  cmd->add_option("--config", a->config, "model config.json (golden-fixture format); default VGGT-1B");
  cmd->add_option("--frames", a->frames, "frames K to reconstruct from")->capture_default_str();
  cmd->add_option("--strategy,--select", a->select,
                  "kcenter | kmeans | uniform | random | online-kcenter | all (--select: the old spelling)")
      ->check(CLI::IsMember({"kcenter", "kmeans", "uniform", "random", "online-kcenter", "all"}))
      ->capture_default_str();
  cmd->add_option("--metric", a->metric,
                  "what kcenter and online-kcenter cover: path (the embedding's path along the sequence) | "
                  "embedding (plain distances, for unordered photo collections); see `select --help`")
      ->check(CLI::IsMember({"path", "embedding"}))
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of random and kmeans")->capture_default_str();
  cmd->add_option("--stride", a->stride, "keep every stride-th frame of INPUT before selecting")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--fps", a->fps,
                  "videos: keep at most N frames per second of video time before selecting (instead of --stride); "
                  "trajectory.tum is stamped with the frames' times in seconds")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--strict", a->strict, "an unreadable frame is an error (default: skipped with a warning)");
  cmd->add_option("--embedding", a->embedding,
                  "selection embedding (kcenter, kmeans, online-kcenter; uniform and random need none): dino (the "
                  "checkpoint's own DINOv2-L: ~4.3 s per frame at 224 px on a 2-core CPU under lavapipe, 1.7x the "
                  "official PyTorch; `bench embed`) | weightfree (no model: milliseconds per frame)")
      ->capture_default_str();
  cmd->add_option("--pooling", a->pooling, "dino: cls (CLS token) | mean (mean of patch tokens)")->capture_default_str();
  cmd->add_option("--embed-res", a->embed_res, "dino: short side frames are resized to (224 or 518)")->capture_default_str();
  cmd->add_option("--mode", a->mode, "preprocessing: crop (width = target size) | pad (square, white)")
      ->check(CLI::IsMember({"crop", "pad"}))
      ->capture_default_str();
  cmd->add_option("--target-size", a->target_size, "model input width (crop) or side (pad), a multiple of 14")
      ->capture_default_str();
  cmd->add_option("--heads", a->heads, "heads to run: " + heads_default_note());
  cmd->add_option("--track-points", a->track_points, "track head: query points on a grid over the first frame")
      ->capture_default_str();
  cmd->add_option("--points-from", a->points_from, "depth (depth map + camera, more accurate) | points (point head)")
      ->check(CLI::IsMember({"depth", "points"}))
      ->capture_default_str();
  auto* pct = cmd->add_option("--conf-percentile", a->conf_percentile,
                              "drop this % of the least confident points (VGGT's demo: 50)")
                  ->check(CLI::Range(0.0, 100.0))
                  ->capture_default_str();
  cmd->add_option("--conf-threshold", a->conf_threshold, "keep points with confidence >= this instead (>= 1: expp1)")
      ->check(CLI::NonNegativeNumber)
      ->excludes(pct);
  cmd->add_option("--colmap-format", a->colmap_format, "colmap/ as text (.txt) | binary (.bin) | both")
      ->check(CLI::IsMember({"text", "binary", "both"}))
      ->capture_default_str();
  cmd->add_flag("--colmap-shared-camera", a->colmap_shared,
                "colmap/: one camera per image size (all frames share one when they share a size)");
  cmd->add_option("--weights-residency", a->residency, "auto | stream (one module at a time) | resident")
      ->check(CLI::IsMember({"auto", "stream", "resident"}))
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output folder DIR")->capture_default_str();
  cmd->add_flag("--view", a->view, "also write DIR/view.html, the 3D page of `vggt-edge view`");
  cmd->add_option("--view-max-points", a->view_max_points, "--view: points in the page at most (a random subset beyond)")
      ->capture_default_str();
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing DIR (only a vggt-edge output)");
  cmd->add_flag("--json", a->json, "print a machine-readable summary on stdout");
  cmd->add_flag("-q,--quiet", a->quiet, "no progress and no summary");
  cmd->callback([a, cmd] {
    a->frames_given = cmd->count("--frames") > 0;
    run(*a);
  });
}

}  // namespace vge::cli
