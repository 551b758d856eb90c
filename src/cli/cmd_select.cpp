// `vggt-edge select INPUT --strategy S --k K ...`: choose K frames of a folder, TUM/ETH3D
// sequence, video or list (or of saved embeddings) with one of the paper's strategies;
// prints the indices, frame names and the objective, optionally a contact sheet.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands.h"
#include "io/atomic_file.h"
#include "io/frames.h"
#include "io/output_rule.h"
#include "pipeline/first_run_shaders.h"
#include "runtime/context.h"
#include "select/contact_sheet.h"
#include "select/embed_frames.h"
#include "select/embedder.h"
#include "select/embeddings_file.h"
#include "select/select.h"

namespace vge::cli {

namespace {

struct SelectArgs {
  std::string input, strategy = "kcenter", metric = "path", first = "frame0", pooling = "cls";
  std::string embeddings, embeddings_out, weights, model_config, sheet, out;
  int64_t k = 0, stride = 1;
  double fps = 0;
  uint64_t seed = 0;
  int max_iters = 100, embed_res = 224, sheet_width = 240;
  bool strict = false, json = false, cpu = false, quiet = false, overwrite = false;
};

constexpr const char* kHelpFooter = R"(
INPUT is an image folder (natural sort; an images/ subfolder is used when the folder has no
images), an ETH3D-SLAM/TUM folder (rgb.txt) or its rgb.txt, a video file (every --stride-th
frame), or a .txt list of image paths. It may be left out when --embeddings is given.

k: k <= 0 is an error. k > N (more than the frames read) is clamped to N with a warning:
all frames are selected.

Unreadable or corrupt frames are skipped with a warning naming them (--strict: an error);
frame indices count the frames that were read. Frames may differ in size.

Embeddings: without --weights, a weight-free embedding (16x16 grayscale thumbnail +
4x4x9 gradient-orientation histogram, L2-normalised, D = 400); the output names it.
--weights W: DINOv2 embeddings from the VGGT checkpoint's aggregator.patch_embed (short side
--embed-res, centre crop, CLS token or --pooling mean, L2-normalised; --model-config for
non-1B checkpoints).

Strategies: uniform u_j = floor(j(N-1)/(k-1)); random (distinct, --seed); kmeans
(k-means++ seeding, Lloyd, the frame nearest each mean; reports the inertia); kcenter and
online-kcenter cover --metric:
  path (default): the embedding's path length along the sequence, frame by frame (plus
    half the mean step, so time always counts): k-center in it is solved exactly, and it
    follows the camera where plain embedding distances saturate (README, *Selection*);
  embedding: the plain distance between embeddings, for unordered photo collections
    (farthest-first from --first, distances on the GPU, a 2-approximation).
online-kcenter takes the frames in order, as a live camera gives them: on the path it keeps
a sketch of 8k path positions and one embedding; on the embedding it runs the doubling
algorithm (at most 2k+1 embeddings held). It reports its radius next to offline kcenter's. Every strategy reports
both objectives (the embedding covering radius, the path radius) and the longest run of
unchosen frames. Indices are printed in ascending order.)";

void warn(nlohmann::json& warnings, const std::string& w) {
  std::fprintf(stderr, "vggt-edge: warning: %s\n", w.c_str());
  warnings.push_back(w);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string resolution_text(const std::map<std::pair<int, int>, int64_t>& res) {
  std::string s;
  for (const auto& [wh, count] : res)
    s += (s.empty() ? "" : ", ") + std::to_string(wh.first) + "x" + std::to_string(wh.second) + " (" +
         std::to_string(count) + ")";
  return s;
}

// The GPU for k-center distances; the CPU when asked, or when no Vulkan device works.
std::unique_ptr<Context> open_gpu(const SelectArgs& a, nlohmann::json& warnings) {
  const auto s = select::parse_strategy(a.strategy);
  if (a.cpu || (s != select::Strategy::KCenter && s != select::Strategy::OnlineKCenter)) return nullptr;
  try {
    return std::make_unique<Context>();
  } catch (const Error& e) {
    warn(warnings, std::string("no usable Vulkan device (") + e.what() + "); k-center distances on the CPU");
    return nullptr;
  }
}

void run_select(const SelectArgs& a) {
  if (a.k <= 0) throw UsageError("--frames " + std::to_string(a.k) + ": must be at least 1");
  if (a.input.empty() && a.embeddings.empty()) throw UsageError("give INPUT (frames) or --embeddings E.safetensors");
  if (!a.sheet.empty() && a.input.empty()) throw UsageError("--sheet needs INPUT: the frames to draw");
  for (const auto& in : {a.input, a.embeddings, a.weights, a.model_config}) io::note_input(in);
  // Before any work: a refused output path fails at once (and again when written).
  for (const auto& [path, what] : {std::pair{a.out, "--out"}, {a.sheet, "--sheet"}, {a.embeddings_out, "--embeddings-out"}})
    if (!path.empty()) io::check_output(path, a.overwrite, what);
  select::SelectOptions opt;
  opt.strategy = select::parse_strategy(a.strategy);
  opt.k = a.k;
  opt.seed = a.seed;
  opt.metric = select::parse_metric(a.metric);
  opt.first = select::parse_first_centre(a.first);
  opt.max_iters = a.max_iters;
  const select::EmbedderOptions eopt{a.weights, select::parse_pooling(a.pooling), a.embed_res, a.model_config};

  nlohmann::json warnings = nlohmann::json::array();
  io::FrameSourceOptions fopt{a.stride, a.strict, [&](const std::string& w) { warn(warnings, w); }, a.fps};
  std::unique_ptr<io::FrameSource> source;
  if (!a.input.empty()) source = io::FrameSource::open(a.input, fopt);

  // Embeddings: from the file, or by embedding every frame of INPUT.
  select::Embeddings emb;
  nlohmann::json shaders;  // the DINO encoder's first-run compilation (pipeline/first_run_shaders.h)
  const auto t_embed = std::chrono::steady_clock::now();
  if (!a.embeddings.empty()) {
    emb = select::read_embeddings(a.embeddings);
    if (source) {  // only needed to draw the sheet: the frames must be the ones embedded
      const int64_t n = source->read_all([](io::Frame&) {});
      if (n != emb.n)
        throw Error(a.embeddings + " holds " + std::to_string(emb.n) + " embeddings but " + a.input + " has " +
                    std::to_string(n) + " readable frames");
      if (emb.names.empty()) emb.names = source->names();
    }
  } else {
    // uniform and random ignore the embedding: the weight-free one (milliseconds per frame) serves
    // for the reported covering radius, unless the embeddings themselves are asked for.
    const bool uses_embedding = (opt.strategy != select::Strategy::Uniform && opt.strategy != select::Strategy::Random) ||
                                !a.embeddings_out.empty();
    auto embedder = select::make_embedder(uses_embedding ? eopt : select::EmbedderOptions{});
    const bool tty = !a.quiet && !a.json && isatty(2);
    // The DINO encoder's pipelines compile on first use (minutes on lavapipe): say so meanwhile.
    std::optional<pipeline::FirstRunShaders> first_run;
    if (embedder->device()) first_run.emplace(*embedder->device());
    emb = select::embed_frames(*source, *embedder, [&](int64_t done) {
      if (tty)
        std::fprintf(stderr, "\rembedding (%s): %lld frames%s", embedder->name().c_str(), (long long)done,
                     first_run ? first_run->progress_note().c_str() : "");
    });
    if (tty) std::fprintf(stderr, "\n");
    if (first_run) {
      shaders = first_run->report();
      first_run->save();
    }
  }
  const double embed_ms = ms_since(t_embed);
  if (!a.embeddings_out.empty()) select::write_embeddings(a.embeddings_out, emb, a.overwrite);
  if (source && source->resolutions().size() > 1)
    warn(warnings, "frames differ in size: " + resolution_text(source->resolutions()) +
                       "; each frame is embedded whole (the sheet letterboxes them)");

  auto gpu = open_gpu(a, warnings);
  const auto t_select = std::chrono::steady_clock::now();
  const auto r = select::select_frames(emb, opt, gpu.get());
  const double select_ms = ms_since(t_select);
  for (const auto& w : r.warnings) warn(warnings, w);

  auto name_of = [&](int64_t i) { return emb.names.empty() ? std::string() : emb.names[size_t(i)]; };
  nlohmann::json frames = nlohmann::json::array();
  for (int64_t i : r.indices) frames.push_back({{"index", i}, {"name", name_of(i)}});
  nlohmann::json out{
      {"input", a.input.empty() ? a.embeddings : a.input},
      {"source", source ? source->kind() : "embeddings file"},
      {"n", emb.n},
      {"skipped_frames", source ? source->skipped() : 0},
      {"strategy", select::strategy_name(r.strategy)},
      {"k_requested", r.k_requested},
      {"k", r.k},
      {"embedding", emb.method},
      {"embedding_dim", emb.dim},
      {"indices", r.indices},
      {"frames", frames},
      {"objective", {{"name", r.objective_name.empty() ? "covering_radius" : r.objective_name},
                     {"value", r.objective_name.empty() ? r.covering_radius : r.objective}}},
      {"covering_radius", r.covering_radius},
      {"path_radius", r.path_radius},
      {"path_mean", r.path_mean},
      {"max_gap_frames", r.max_gap_frames},
      {"details", r.details},
      {"timings_ms", {{"embed", embed_ms}, {"select", select_ms}}},
      {"shaders", shaders},
      {"warnings", warnings},
  };

  if (!a.sheet.empty()) {
    std::vector<select::SheetTile> tiles;
    source->read_selected(r.indices, [&](io::Frame& f) { tiles.push_back({f.image, "#" + std::to_string(f.index)}); });
    select::write_contact_sheet(a.sheet, select::make_contact_sheet(tiles, a.sheet_width), a.overwrite);
    out["sheet"] = a.sheet;
  }
  if (!a.out.empty()) io::write_file_atomic(a.out, out.dump(2) + "\n", a.overwrite);
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("%s: %lld of %lld frames (%s %s), embedding %s\n", select::strategy_name(r.strategy), (long long)r.k,
              (long long)emb.n, out["source"].get<std::string>().c_str(), out["input"].get<std::string>().c_str(),
              emb.method.c_str());
  if (!r.objective_name.empty() && r.objective_name != "covering_radius" && r.objective_name != "path_radius")
    std::printf("  %s %.6g\n", r.objective_name.c_str(), r.objective);
  std::printf("  covering radius %.6g (embedding), path radius %.6g (mean %.6g), longest gap %lld frames",
              r.covering_radius, r.path_radius, r.path_mean, (long long)r.max_gap_frames);
  if (r.details.contains("offline_kcenter_radius"))
    std::printf("\n  offline kcenter %.6g; online bound %.6g, optimum >= %.6g",
                r.details["offline_kcenter_radius"].get<double>(), r.details["radius_bound"].get<double>(),
                r.details["optimum_lower_bound"].get<double>());
  if (r.details.contains("offline_kcenter_path_radius"))
    std::printf("\n  offline kcenter path radius %.6g", r.details["offline_kcenter_path_radius"].get<double>());
  if (r.details.contains("backend")) std::printf("  [%s]", r.details["backend"].get<std::string>().c_str());
  std::printf("\n  index  frame\n");
  for (int64_t i : r.indices) std::printf("  %5lld  %s\n", (long long)i, name_of(i).c_str());
  if (!a.sheet.empty()) std::printf("  contact sheet: %s\n", a.sheet.c_str());
}

}  // namespace

void add_select_command(CLI::App& app) {
  auto a = std::make_shared<SelectArgs>();
  auto* cmd = app.add_subcommand("select", "Choose a subset of frames (uniform, random, kmeans, kcenter, online-kcenter)");
  cmd->footer(kHelpFooter);
  cmd->add_option("input", a->input, "frames: image folder, TUM/ETH3D folder or rgb.txt, video, or .txt list of images");
  cmd->add_option("--strategy", a->strategy, "uniform | random | kmeans | kcenter | online-kcenter")
      ->check(CLI::IsMember({"uniform", "random", "kmeans", "kcenter", "online-kcenter"}))
      ->capture_default_str();
  cmd->add_option("--frames,--k", a->k, "frames K to select (K > N: all N, with a warning; --k: the old spelling)")->required();
  cmd->add_option("--seed", a->seed, "seed of random, kmeans (k-means++) and --first random")->capture_default_str();
  cmd->add_option("--metric", a->metric, "what kcenter and online-kcenter cover: path | embedding")
      ->check(CLI::IsMember({"path", "embedding"}))
      ->capture_default_str();
  cmd->add_option("--first", a->first, "kcenter's first centre with --metric embedding: frame0 | medoid | random")
      ->check(CLI::IsMember({"frame0", "medoid", "random"}))
      ->capture_default_str();
  cmd->add_option("--max-iters", a->max_iters, "kmeans: Lloyd iterations at most")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--stride", a->stride, "keep every stride-th frame of INPUT")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--fps", a->fps, "videos: keep at most N frames per second of video time (instead of --stride)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--strict", a->strict, "an unreadable frame is an error (default: skipped with a warning)");
  cmd->add_option("--embeddings", a->embeddings, "reuse embeddings from E.safetensors (tensor 'embeddings' [N, D])");
  cmd->add_option("--embeddings-out", a->embeddings_out, "save the embeddings to E.safetensors");
  cmd->add_option("--weights", a->weights, "DINOv2 embeddings from this VGGT checkpoint");
  cmd->add_option("--config,--model-config", a->model_config,
                  "config.json of the checkpoint (default VGGT-1B; --model-config: the old spelling)");
  cmd->add_option("--pooling", a->pooling, "DINOv2 frame vector: cls | mean (of patch tokens)")
      ->check(CLI::IsMember({"cls", "mean"}))
      ->capture_default_str();
  cmd->add_option("--embed-res", a->embed_res, "DINOv2 selection resolution, short side (224 or 518)")->capture_default_str();
  cmd->add_flag("--cpu", a->cpu, "k-center distances on the CPU instead of the Vulkan device");
  cmd->add_option("--sheet", a->sheet, "write a contact sheet of the chosen frames (.png/.jpg)");
  cmd->add_option("--sheet-width", a->sheet_width, "contact sheet cell width in pixels")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--out", a->out, "also write the JSON result to this file");
  cmd->add_flag("--overwrite", a->overwrite, "replace existing --out / --sheet / --embeddings-out files (never an input)");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->add_flag("-q,--quiet", a->quiet, "no progress on stderr");
  cmd->callback([a] { run_select(*a); });
}

}  // namespace vge::cli
