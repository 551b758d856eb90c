// `vggt-edge sweep DATASET --strategies uniform,random,kmeans,kcenter --sizes 5,10,15,20,30
//  [--seeds 5] [--weights W] --out DIR`: every selection strategy x subset size
// (x seed) on a posed dataset. Without weights each subset is scored by its
// ground-truth coverage (eval/coverage.h), so strategies can be judged before the
// model runs; writes DIR/results.csv, DIR/coverage_radius.png, DIR/coverage_mean.png.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "cli/commands.h"
#include "eval/sweep.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "select/embedder.h"
#include "select/sampling.h"
#include "select/select.h"

namespace vge::cli {

namespace {

struct SweepArgs {
  std::string dataset, out, weights, strategies = "uniform,random,kmeans,kcenter", sizes = "5,10,15,20,30";
  int seeds = 5;
  double max_dt = 0.02;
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

// Content-aware strategies need one embedding per frame: the weight-free embedder
// of src/select on the frames' images (the DINOv2 one arrives with the model).
select::Embeddings embed_pool(const std::vector<io::DatasetFrame>& pool) {
  auto embedder = select::make_embedder({});
  select::Embeddings e;
  e.n = int64_t(pool.size());
  e.dim = embedder->dim();
  e.method = embedder->name();
  e.data.resize(size_t(e.n * e.dim));
  for (size_t i = 0; i < pool.size(); ++i) {
    const cv::Mat bgr = cv::imread(pool[i].image.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw io::IoError(pool[i].image.string() + ": cannot read image (needed to embed the frame)");
    embedder->embed({&bgr, 1}, {e.data.data() + i * size_t(e.dim), size_t(e.dim)});
    e.names.push_back(pool[i].image.filename().string());
  }
  return e;
}

void run(const SweepArgs& a) {
  if (!a.weights.empty())
    throw Error("--weights " + a.weights +
                ": running VGGT on each subset needs the model, which is not in this build yet; "
                "run without --weights for the ground-truth coverage sweep");
  const auto ds = io::open_dataset(a.dataset, io::AssociationOptions{a.max_dt, false});
  std::vector<io::DatasetFrame> pool;
  std::vector<io::CameraToWorld> poses;
  for (const auto& f : ds.frames)
    if (f.gt) {
      pool.push_back(f);
      poses.push_back(*f.gt);
    }
  if (poses.empty()) throw Error(a.dataset + ": no frame has ground truth (groundtruth.txt), nothing to sweep");

  eval::SweepConfig config;
  config.strategies = split(a.strategies);
  for (const auto& s : split(a.sizes)) {
    try {
      config.sizes.push_back(std::stoi(s));
    } catch (const std::exception&) {
      throw Error("--sizes: '" + s + "' is not a number");
    }
  }
  config.seeds = a.seeds;
  bool needs_embeddings = false;
  for (const auto& s : config.strategies) {
    const auto st = select::parse_strategy(s);  // names the valid choices on error
    needs_embeddings |= st != select::Strategy::Uniform && st != select::Strategy::Random;
  }
  select::Embeddings emb;
  if (needs_embeddings) emb = embed_pool(pool);

  const eval::SubsetChooser choose = [&](const std::string& strategy, int n, int k, uint64_t seed) {
    const auto st = select::parse_strategy(strategy);
    std::vector<int64_t> idx;
    if (st == select::Strategy::Uniform) idx = select::select_uniform(n, k);
    else if (st == select::Strategy::Random) idx = select::select_random(n, k, seed);
    else {
      select::SelectOptions o;
      o.strategy = st;
      o.k = k;
      o.seed = seed;
      idx = select::select_frames(emb, o, nullptr).indices;  // CPU: the pools here are small
    }
    return std::vector<int>(idx.begin(), idx.end());
  };
  const auto result = eval::run_coverage_sweep(poses, choose, config);

  std::filesystem::create_directories(a.out);
  const std::string name = std::filesystem::canonical(a.dataset).filename().string();
  eval::write_sweep_csv(std::filesystem::path(a.out) / "results.csv", result, name);
  eval::plot_sweep(a.out, result, name);
  std::printf("%s: %d of %zu frames have ground truth; %d seed(s)%s\n", name.c_str(), result.pool, ds.frames.size(),
              a.seeds, needs_embeddings ? (", embeddings: " + emb.method).c_str() : "");
  for (int k : result.skipped_sizes)
    std::printf("  size %d skipped: more than the %d frames with ground truth\n", k, result.pool);
  std::printf("%s", eval::format_sweep_table(result).c_str());
  std::printf("wrote %s/results.csv, coverage_radius.png, coverage_mean.png\n", a.out.c_str());
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("sweep", "Compare frame-selection strategies over subset sizes on a posed dataset");
  auto a = std::make_shared<SweepArgs>();
  cmd->add_option("dataset", a->dataset, "ETH3D/TUM folder (rgb.txt + groundtruth.txt)")->required();
  cmd->add_option("--strategies", a->strategies, "comma-separated: uniform,random,kmeans,kcenter,online-kcenter")
      ->capture_default_str();
  cmd->add_option("--sizes", a->sizes, "comma-separated subset sizes")->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "runs per strategy and size (seeds 0..N-1), reported as mean +- std")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--weights", a->weights, "VGGT weights: score subsets by ATE (needs the model; not yet available)");
  cmd->add_option("--max-dt", a->max_dt, "frame-to-ground-truth association window, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([a] { run(*a); });
}

}  // namespace vge::cli
