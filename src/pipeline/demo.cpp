#include "pipeline/demo.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "eval/coverage.h"
#include "eval/sweep.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/output_rule.h"
#include "io/staged_output_dir.h"
#include "pipeline/weights_locator.h"
#include "runtime/context.h"
#include "select/contact_sheet.h"
#include "select/embedder.h"
#include "select/sampling.h"
#include "select/select.h"

namespace vge::pipeline {

namespace fs = std::filesystem;
using io::StagedOutputDir;

namespace {

constexpr const char* kStrategies[] = {"uniform", "random", "kmeans", "kcenter"};

struct Pool {
  std::vector<io::DatasetFrame> frames;  // the frames with ground truth
  std::vector<io::CameraToWorld> poses;
  std::vector<cv::Mat> images;           // BGR, for the embedding and the sheets
  select::Embeddings embeddings;
};

Pool load_pool(const fs::path& data) {
  Pool p;
  const io::Dataset ds = io::open_dataset(data);
  auto embedder = select::make_embedder({});
  for (const auto& f : ds.frames) {
    if (!f.gt) continue;
    cv::Mat bgr = cv::imread(f.image.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw io::IoError(f.image.string() + ": cannot read the demo frame");
    p.frames.push_back(f);
    p.poses.push_back(*f.gt);
    p.images.push_back(bgr);
  }
  if (p.frames.size() < 3) throw Error(data.string() + ": the demo needs at least 3 frames with ground truth");
  auto& e = p.embeddings;
  e.n = int64_t(p.images.size());
  e.dim = embedder->dim();
  e.method = embedder->name();
  e.data.resize(size_t(e.n * e.dim));
  embedder->embed(p.images, e.data);
  for (const auto& f : p.frames) e.names.push_back(f.image.filename().string());
  return p;
}

std::vector<int64_t> choose(const Pool& p, const std::string& strategy, int64_t k, uint64_t seed, Context* gpu) {
  select::SelectOptions o;
  o.strategy = select::parse_strategy(strategy);
  o.k = k;
  o.seed = seed;
  return select::select_frames(p.embeddings, o, gpu).indices;
}

nlohmann::json coverage_json(const eval::Coverage& c) {
  return {{"pose_radius", c.pose_radius},
          {"pose_mean", c.pose_mean},
          {"position_radius_m", c.position_radius},
          {"rotation_radius_deg", c.rotation_radius_deg}};
}

// Which strategy covered the cameras best (radius, then mean) and why, in one line.
std::string coverage_verdict(const nlohmann::json& strategies) {
  std::string best;
  double best_radius = 0, best_mean = 0;
  for (const auto& [name, j] : strategies.items()) {
    const double radius = j["coverage"]["pose_radius"], mean = j["coverage"]["pose_mean"];
    if (best.empty() || radius < best_radius - 1e-12 || (std::abs(radius - best_radius) <= 1e-12 && mean < best_mean))
      best = name, best_radius = radius, best_mean = mean;
  }
  const double kc = strategies["kcenter"]["coverage"]["pose_radius"], un = strategies["uniform"]["coverage"]["pose_radius"];
  char line[600];
  std::snprintf(line, sizeof line,
                "  best coverage: %s (radius %.3f, mean %.3f; a tie on the radius goes to the lower mean)\n"
                "  kcenter %s uniform (radius %.3f vs %.3f): k-center covers the path the embedding walks along\n"
                "  the sequence, so frames go where the view changes most; uniform spaces them evenly in time,\n"
                "  which is hard to beat while the camera moves at a steady pace",
                best.c_str(), best_radius, best_mean, kc < un - 1e-12 ? "beats" : kc <= un + 1e-12 ? "ties" : "trails",
                kc, un);
  return line;
}

// Selection with each strategy: contact sheet, choice, and its ground-truth coverage.
void make_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::IoError(dir.string() + ": cannot create folder: " + ec.message());
}

nlohmann::json run_selection(const Pool& p, int64_t k, const fs::path& out, Context* gpu, const DemoCallbacks& cb) {
  make_folder(out / "selection");
  make_folder(out / "coverage");
  nlohmann::json strategies = nlohmann::json::object();
  std::string csv = "strategy,frames,pose_radius,pose_mean,position_radius_m,rotation_radius_deg\n";
  for (const char* s : kStrategies) {
    const auto idx = choose(p, s, k, 0, gpu);
    std::vector<select::SheetTile> tiles;
    nlohmann::json names = nlohmann::json::array();
    for (int64_t i : idx) {
      tiles.push_back({p.images[size_t(i)], "#" + std::to_string(i)});
      names.push_back(p.embeddings.names[size_t(i)]);
    }
    select::write_contact_sheet(out / "selection" / (std::string(s) + ".png"), select::make_contact_sheet(tiles, 200));
    const auto cov = eval::subset_coverage(p.poses, std::vector<int>(idx.begin(), idx.end()));
    const nlohmann::json j{{"strategy", s}, {"indices", idx}, {"frames", names}, {"coverage", coverage_json(cov)}};
    io::write_file_atomic(out / "selection" / (std::string(s) + ".json"), j.dump(2) + "\n", false);
    strategies[s] = j;
    char line[200];
    std::snprintf(line, sizeof line, "%s,%lld,%.6f,%.6f,%.6f,%.6f\n", s, (long long)k, cov.pose_radius, cov.pose_mean,
                  cov.position_radius, cov.rotation_radius_deg);
    csv += line;
    std::snprintf(line, sizeof line, "  %-8s frames %-24s covering radius %.3f (%.2f m, %.1f deg), mean %.3f", s,
                  nlohmann::json(idx).dump().c_str(), cov.pose_radius, cov.position_radius, cov.rotation_radius_deg,
                  cov.pose_mean);
    if (cb.say) cb.say(line);
  }
  io::write_file_atomic(out / "coverage" / "coverage.csv", csv, false);
  if (cb.say) cb.say(coverage_verdict(strategies));
  return strategies;
}

// Coverage of every strategy over subset sizes (5 seeds), as `vggt-edge sweep` does.
void run_sweep(const Pool& p, const fs::path& out, const std::string& name) {
  eval::SweepConfig config;
  config.strategies.assign(std::begin(kStrategies), std::end(kStrategies));
  for (int k = 2; k <= int(p.frames.size()); k += 2) config.sizes.push_back(k);
  config.seeds = 5;
  const eval::SubsetChooser chooser = [&](const std::string& s, int n, int k, uint64_t seed) {
    (void)n;
    const auto idx = choose(p, s, k, seed, nullptr);  // CPU: 16 frames
    return std::vector<int>(idx.begin(), idx.end());
  };
  const auto result = eval::run_coverage_sweep(p.poses, chooser, config);
  eval::write_sweep_csv(out / "coverage" / "results.csv", result, name);
  eval::plot_sweep(out / "coverage", result, name);
}

DemoResult run_in(const DemoOptions& o, const DemoCallbacks& cb, Context* ctx_in, StagedOutputDir& dir,
                  std::chrono::steady_clock::time_point t0) {
  auto say = [&](const std::string& s) {
    if (cb.say) cb.say(s);
  };
  const fs::path& stage = dir.staging();
  const std::string name = fs::canonical(o.data).filename().string();

  std::unique_ptr<Context> owned;
  Context* gpu = ctx_in;
  if (!gpu) {
    try {
      owned = std::make_unique<Context>();
      gpu = owned.get();
    } catch (const Error& e) {
      say(std::string("no usable Vulkan device (") + e.what() + "): selection on the CPU, no reconstruction");
    }
  }

  const Pool pool = load_pool(o.data);
  say("sequence " + name + ": " + std::to_string(pool.frames.size()) + " frames with ground truth; each strategy picks " +
      std::to_string(o.select_k) + " (embedding " + pool.embeddings.method + ")");
  nlohmann::json summary{{"producer", "vggt-edge demo"}, {"data", o.data.string()}, {"frames_with_ground_truth", pool.frames.size()}};
  summary["selection"] = run_selection(pool, o.select_k, stage, gpu, cb);
  run_sweep(pool, stage, name);
  say("coverage sweep over subset sizes: coverage/results.csv, coverage_radius.png, coverage_mean.png");

  const auto weights = find_weights(o.weights);
  if (weights && gpu) {
    say("weights " + weights->path.string() + " (" + weights->source + "): reconstructing from " +
        std::to_string(o.reconstruct_frames) + " kcenter frames...");
    if (gpu->caps().type == "cpu" && o.config.empty())
      say("  note: VGGT-1B on a CPU Vulkan device (" + gpu->caps().name + ") needs about 4 CPU-minutes per " +
          "518-wide frame (measured on 2 cores); --frames and --target-size trade accuracy for time");
    ReconstructOptions r;
    r.input = o.data;
    r.out = stage / "reconstruction";
    r.weights = weights->path;
    r.weights_source = weights->source;
    r.config = o.config;
    r.frames.strategy = "kcenter";
    r.frames.frames = o.reconstruct_frames;
    r.target_size = o.target_size;
    const auto res = reconstruct(r, cb.reconstruct, gpu);
    summary["reconstruction"] = {{"folder", "reconstruction"}, {"eval", res.report.value("eval", nlohmann::json())},
                                 {"timings_s", res.report["timings_s"]}};
  } else {
    summary["reconstruction"] = nullptr;
    summary["reconstruction_skipped"] = weights ? "no Vulkan device" : "no weights";
  }
  summary["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_file_atomic(stage / "demo.json", summary.dump(2) + "\n", false);
  dir.commit();
  return {dir.final_path(), summary};
}

}  // namespace

DemoResult run_demo(const DemoOptions& o, const DemoCallbacks& cb, Context* ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  if (!fs::is_directory(o.data, ec)) throw Error(o.data.string() + ": the demo sequence is missing (pass --data DIR)");
  io::note_input(o.data);
  // With --overwrite the demo replaces its own earlier output (demo.json marks it), never another folder.
  StagedOutputDir dir(o.out, o.overwrite, "demo.json");
  try {
    return run_in(o, cb, ctx, dir, t0);
  } catch (const io::IoError& e) {
    throw io::IoError(dir.explain_failure(e.what()));
  }
}

}  // namespace vge::pipeline
