// `vggt-edge sweep DATASET --strategies uniform,random,kmeans,kcenter --sizes 5,10,15,20,30
//  [--seeds 5] [--weights W [--config C] [--target-size N]] --out DIR [--json]`: every
// selection strategy x subset size (x seed) on a posed dataset. Each subset is scored by
// its ground-truth coverage (eval/coverage.h), so strategies can be judged before the
// model runs; with weights also by the ATE of VGGT's cameras on it
// (pipeline/subset_cameras.h), as the VGGT paper's Fig. 5/6. Writes DIR/results.csv,
// DIR/coverage_radius.png, DIR/coverage_mean.png (+ DIR/ate_vs_frames.png with weights).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "cli/commands.h"
#include "eval/sweep.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/output_rule.h"
#include "io/staged_output_dir.h"
#include "pipeline/subset_cameras.h"
#include "pipeline/weights_locator.h"
#include "select/embedder.h"
#include "select/embeddings_file.h"
#include "select/sampling.h"
#include "select/select.h"

namespace vge::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct SweepArgs {
  std::string dataset, out, weights, config, strategies = "uniform,random,kmeans,kcenter", sizes = "5,10,15,20,30";
  std::string embedding, pooling = "cls";  // embedding empty: dino with weights, weightfree without
  std::string embeddings_file;             // --embeddings: the pool's embeddings, precomputed
  int seeds = 5, target_size = 518, embed_res = 224;
  double max_dt = 0.02;
  bool json = false, overwrite = false, model_options_given = false;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Content-aware strategies need one embedding per frame, from the embedder reconstruct
// selects with (cli/cmd_reconstruct.cpp): the checkpoint's own DINOv2 when there are
// weights, the weight-free one otherwise — so a cell's subset is the one reconstruct
// would run on. Batched as the embedder prefers (DINOv2: several frames per dispatch).
select::Embeddings embed_pool(const std::vector<io::DatasetFrame>& pool, const select::EmbedderOptions& options) {
  auto embedder = select::make_embedder(options);
  select::Embeddings e;
  e.n = int64_t(pool.size());
  e.dim = embedder->dim();
  e.method = embedder->name();
  e.data.resize(size_t(e.n * e.dim));
  const size_t batch = size_t(std::max<int64_t>(1, embedder->batch_size()));
  for (size_t first = 0; first < pool.size(); first += batch) {
    std::vector<cv::Mat> frames;
    for (size_t i = first; i < std::min(pool.size(), first + batch); ++i) {
      std::error_code ec;  // checked first: OpenCV would log its own warning for a missing file
      cv::Mat bgr = std::filesystem::is_regular_file(pool[i].image, ec)
                        ? cv::imread(pool[i].image.string(), cv::IMREAD_COLOR)
                        : cv::Mat();
      if (bgr.empty()) throw io::IoError(pool[i].image.string() + ": cannot read image (needed to embed the frame)");
      frames.push_back(std::move(bgr));
      e.names.push_back(pool[i].image.filename().string());
    }
    embedder->embed(frames, {e.data.data() + first * size_t(e.dim), frames.size() * size_t(e.dim)});
  }
  return e;
}

select::EmbedderOptions embedder_options(const SweepArgs& a, const std::optional<pipeline::WeightsLocation>& weights) {
  const std::string kind = a.embedding.empty() ? (weights ? "dino" : "weightfree") : a.embedding;
  if (kind == "weightfree") return {};
  if (!weights)
    throw UsageError("--embedding dino: the DINOv2 embedding comes from the VGGT checkpoint: pass --weights (or set "
                "VGGT_EDGE_WEIGHTS)");
  return {weights->path, select::parse_pooling(a.pooling), a.embed_res, a.config};
}

// The model runs only when asked for: --weights or $VGGT_EDGE_WEIGHTS. The cache file
// reconstruct falls back to is not used, so a plain `sweep` stays the fast weight-free one.
std::optional<pipeline::WeightsLocation> model_weights(const SweepArgs& a) {
  auto w = pipeline::find_weights(a.weights);  // a named file that does not exist is an error
  if (w && w->source == "cache") w.reset();
  if (!w && a.model_options_given)
    throw UsageError("--config and --target-size set up the model: pass --weights (or set VGGT_EDGE_WEIGHTS)");
  return w;
}

eval::SweepConfig parse_config(const SweepArgs& a, bool& needs_embeddings) {
  eval::SweepConfig config;
  config.strategies = split(a.strategies);
  for (const auto& s : split(a.sizes)) {
    try {
      config.sizes.push_back(std::stoi(s));
    } catch (const std::exception&) {
      throw UsageError("--sizes: '" + s + "' is not a number");
    }
  }
  config.seeds = a.seeds;
  needs_embeddings = false;
  for (const auto& s : config.strategies) {
    const auto st = select::parse_strategy_spec(s).strategy;  // names the valid choices on error
    needs_embeddings |= st != select::Strategy::Uniform && st != select::Strategy::Random;
  }
  return config;
}

// The frames with ground truth: the pool every subset is drawn from.
std::vector<io::DatasetFrame> ground_truth_pool(const io::Dataset& ds, const std::string& dataset, bool with_model) {
  std::vector<io::DatasetFrame> pool;
  for (const auto& f : ds.frames)
    if (f.gt) pool.push_back(f);
  if (!pool.empty()) return pool;
  const std::string needs = with_model ? "the ATE of each subset needs the ground-truth camera poses"
                                       : "the coverage of each subset needs the ground-truth camera poses";
  if (!ds.groundtruth)
    throw Error(dataset + ": no groundtruth.txt; " + needs + " (a TUM/ETH3D folder: rgb.txt + groundtruth.txt)");
  throw Error(dataset + ": no frame has ground truth within --max-dt of its timestamp; " + needs);
}

nlohmann::json cell_json(const eval::SweepResult& r, const eval::SweepCell& c) {
  nlohmann::json j{{"strategy", c.strategy},
                   {"frames", c.frames},
                   {"runs", c.runs},
                   {"coverage",
                    {{"pose_radius", {{"mean", c.mean.pose_radius}, {"std", c.std.pose_radius}}},
                     {"pose_mean", {{"mean", c.mean.pose_mean}, {"std", c.std.pose_mean}}},
                     {"position_radius_rel", {{"mean", c.mean.position_radius_rel}, {"std", c.std.position_radius_rel}}},
                     {"rotation_radius_deg", {{"mean", c.mean.rotation_radius_deg}, {"std", c.std.rotation_radius_deg}}}}}};
  if (!r.scored) return j;
  if (!c.scored_runs) {
    j["ate"] = nullptr;
    j["ate_unavailable"] = c.unscored_reason;
    return j;
  }
  j["ate"] = {{"runs", c.scored_runs},
              {"rmse", {{"mean", c.accuracy_mean.ate_rmse}, {"std", c.accuracy_std.ate_rmse}}},
              {"rpe_trans_rmse", {{"mean", c.accuracy_mean.rpe_trans_rmse}, {"std", c.accuracy_std.rpe_trans_rmse}}},
              {"rpe_rot_deg_rmse", {{"mean", c.accuracy_mean.rpe_rot_deg_rmse}, {"std", c.accuracy_std.rpe_rot_deg_rmse}}}};
  return j;
}

void run(const SweepArgs& a) {
  const auto t_start = Clock::now();
  bool needs_embeddings = false;
  const eval::SweepConfig config = parse_config(a, needs_embeddings);
  const auto weights = model_weights(a);
  const select::EmbedderOptions embedding = embedder_options(a, weights);
  for (const auto& in : {a.dataset, a.config, a.embeddings_file}) io::note_input(in);
  if (weights) io::note_input(weights->path);
  // Before any work, so an occupied --out fails at once; the folder appears only when complete.
  io::StagedOutputDir out(a.out, a.overwrite, "results.csv");
  const bool tty = !a.json && isatty(fileno(stderr));
  const auto warn = [tty](const std::string& m) {
    std::fprintf(stderr, "%svggt-edge: warning: %s\n", tty ? "\r\033[K" : "", m.c_str());
  };
  const auto ds = io::open_dataset(a.dataset, io::AssociationOptions{a.max_dt, false});
  const auto pool = ground_truth_pool(ds, a.dataset, weights.has_value());
  std::vector<io::CameraToWorld> poses;
  for (const auto& f : pool) poses.push_back(*f.gt);

  // Before the frames are embedded: an unusable checkpoint fails with every problem named.
  std::unique_ptr<pipeline::SubsetCameraScorer> scorer;
  if (weights) {
    if (tty) std::fprintf(stderr, "checkpoint ...");
    scorer = std::make_unique<pipeline::SubsetCameraScorer>(
        pool, pipeline::SubsetCameraOptions{weights->path, a.config, io::PreprocessMode::Crop, a.target_size});
    if (tty)
      std::fprintf(stderr, "\r\033[Kcheckpoint %s ok (camera head), weights %s, device %s\n",
                   scorer->config().name.c_str(), scorer->streamed() ? "streamed per module" : "resident",
                   scorer->device_name().c_str());
  }
  select::Embeddings emb;
  if (needs_embeddings && !a.embeddings_file.empty()) {
    emb = select::read_embeddings(a.embeddings_file);
    if (emb.n != int64_t(pool.size()))
      throw Error(a.embeddings_file + " holds " + std::to_string(emb.n) + " embeddings but " + a.dataset + " has " +
                  std::to_string(pool.size()) + " frames with ground truth (the sweep's pool, in order)");
  } else if (needs_embeddings) {
    if (tty) std::fprintf(stderr, "embedding %zu frames ...", pool.size());
    emb = embed_pool(pool, embedding);  // the embedder's device memory is freed before the model runs
    if (tty) std::fprintf(stderr, "\r\033[K");
  }

  const eval::SubsetChooser choose = [&](const std::string& strategy, int n, int k, uint64_t seed) {
    const auto [st, metric] = select::parse_strategy_spec(strategy);
    std::vector<int64_t> idx;
    if (st == select::Strategy::Uniform) idx = select::select_uniform(n, k);
    else if (st == select::Strategy::Random) idx = select::select_random(n, k, seed);
    else {
      select::SelectOptions o;
      o.strategy = st;
      o.metric = metric;
      o.k = k;
      o.seed = seed;
      idx = select::select_frames(emb, o, nullptr).indices;  // CPU: the pools here are small
    }
    return std::vector<int>(idx.begin(), idx.end());
  };
  std::string run_label;  // "model run 3/12 (5 frames)": the progress line's prefix
  eval::SubsetScorer score;
  if (scorer)
    score = [&](const std::vector<int>& chosen) {
      return scorer->score(chosen, [&](const std::string& stage, int64_t done, int64_t total) {
        if (tty)
          std::fprintf(stderr, "\r\033[K%s: %s %lld/%lld", run_label.c_str(), stage.c_str(), (long long)done,
                       (long long)total);
      });
    };
  const eval::SweepProgress progress = [&](int done, int total, const std::vector<int>& chosen) {
    run_label = "model run " + std::to_string(done + 1) + "/" + std::to_string(total) + " (" +
                std::to_string(chosen.size()) + " frames)";
    if (tty) std::fprintf(stderr, "\r\033[K%s", run_label.c_str());
  };
  const auto t_sweep = Clock::now();
  const auto result = eval::run_sweep(poses, choose, config, score, progress);
  const double sweep_seconds = seconds_since(t_sweep);
  if (tty && scorer) std::fprintf(stderr, "\r\033[K");

  const std::string name = std::filesystem::canonical(a.dataset).filename().string();
  std::vector<std::string> files;
  try {
    eval::write_sweep_csv(out.staging() / "results.csv", result, name);
    files = eval::plot_sweep(out.staging(), result, name);
    out.commit();
  } catch (const io::IoError& e) {
    throw io::IoError(out.explain_failure(e.what()));
  }
  files.insert(files.begin(), "results.csv");

  std::set<std::string> unscored;  // one warning per reason (a size below 3 repeats per strategy)
  for (const auto& c : result.cells)
    if (result.scored && c.scored_runs < c.runs && unscored.insert(c.unscored_reason).second)
      warn("size " + std::to_string(c.frames) + ": no ATE for some subsets: " + c.unscored_reason);
  if (result.scored && std::find(files.begin(), files.end(), "ate_vs_frames.png") == files.end())
    warn("no subset has an ATE: ate_vs_frames.png not written");
  if (a.json) {
    for (int k : result.skipped_sizes)
      warn("size " + std::to_string(k) + " skipped: more than the " + std::to_string(result.pool) +
           " frames with ground truth");
    nlohmann::json cells = nlohmann::json::array();
    for (const auto& c : result.cells) cells.push_back(cell_json(result, c));
    nlohmann::json j{{"dataset", name},
                     {"frames", ds.frames.size()},
                     {"pool", result.pool},
                     {"seeds", a.seeds},
                     {"embedding", needs_embeddings ? nlohmann::json(emb.method) : nlohmann::json(nullptr)},
                     {"skipped_sizes", result.skipped_sizes},
                     {"cells", cells},
                     {"out", a.out},
                     {"files", files},
                     {"timings_s", {{"sweep", sweep_seconds}, {"total", seconds_since(t_start)}}}};
    if (scorer)
      j["model"] = {{"weights", weights->path.string()}, {"found_by", weights->source},
                    {"config", scorer->config().name}, {"device", scorer->device_name()},
                    {"target_size", a.target_size}, {"streamed", scorer->streamed()}, {"runs", result.scored_subsets}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: %d of %zu frames have ground truth; %d seed(s)%s\n", name.c_str(), result.pool, ds.frames.size(),
              a.seeds, needs_embeddings ? (", embeddings: " + emb.method).c_str() : "");
  if (scorer)
    std::printf("VGGT (%s, camera head, %d px wide) on %d distinct subsets in %.1f s on %s\n",
                scorer->config().name.c_str(), a.target_size, result.scored_subsets, sweep_seconds,
                scorer->device_name().c_str());
  for (int k : result.skipped_sizes)
    std::printf("  size %d skipped: more than the %d frames with ground truth\n", k, result.pool);
  std::printf("%s", eval::format_sweep_table(result).c_str());
  std::string written;
  for (const auto& f : files) written += (written.empty() ? "" : ", ") + f;
  std::printf("wrote %s/%s\n", a.out.c_str(), written.c_str());
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("sweep", "Compare frame-selection strategies over subset sizes on a posed dataset");
  auto a = std::make_shared<SweepArgs>();
  cmd->footer(R"(
Every subset is scored by its ground-truth coverage. With --weights (or $VGGT_EDGE_WEIGHTS; the
cache file reconstruct falls back to is not used here) VGGT also runs on each distinct subset, camera
head only, and the ATE RMSE of its cameras after Sim(3) alignment to the ground truth is reported
(RPE too in results.csv), plus DIR/ate_vs_frames.png. kmeans and kcenter embed the frames as
reconstruct does: with weights the checkpoint's own DINOv2 (--embedding weightfree: the
weight-free sweep's subsets), without them the weight-free embedding.)");
  cmd->add_option("dataset", a->dataset, "ETH3D/TUM folder (rgb.txt + groundtruth.txt)")->required();
  cmd->add_option("--strategies", a->strategies, "comma-separated: uniform,random,kmeans,kcenter,online-kcenter; kcenter and online-kcenter "
                  "take a metric, e.g. kcenter:embedding (default :path)")
      ->capture_default_str();
  cmd->add_option("--sizes", a->sizes, "comma-separated subset sizes")->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "runs per strategy and size (seeds 0..N-1), reported as mean +- std")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--weights", a->weights, "VGGT checkpoint: also score each subset by the ATE of VGGT's cameras");
  auto* config = cmd->add_option("--config", a->config, "model config.json (golden-fixture format); default VGGT-1B");
  auto* target = cmd->add_option("--target-size", a->target_size, "model input width, a multiple of 14 (with --weights)")
                     ->capture_default_str();
  cmd->add_option("--embedding", a->embedding,
                  "kmeans/kcenter embedding: dino (the checkpoint's DINOv2; the default with weights) | weightfree")
      ->check(CLI::IsMember({"dino", "weightfree"}));
  cmd->add_option("--embeddings", a->embeddings_file,
                  "precomputed embeddings of the frames with ground truth, in order (`select --embeddings-out`): "
                  "no frame is read")
      ->excludes("--embedding");
  cmd->add_option("--pooling", a->pooling, "dino: cls (CLS token) | mean (mean of patch tokens)")
      ->check(CLI::IsMember({"cls", "mean"}))
      ->capture_default_str();
  cmd->add_option("--embed-res", a->embed_res, "dino: short side frames are resized to (224 or 518)")
      ->capture_default_str();
  cmd->add_option("--max-dt", a->max_dt, "frame-to-ground-truth association window, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output folder DIR (must not exist; it appears when the sweep is complete)")->required();
  cmd->add_flag("--overwrite", a->overwrite, "replace DIR when it holds an earlier sweep (results.csv)");
  cmd->add_flag("--json", a->json, "print a machine-readable summary on stdout");
  cmd->callback([a, config, target] {
    a->model_options_given = config->count() > 0 || target->count() > 0;
    run(*a);
  });
}

}  // namespace vge::cli
