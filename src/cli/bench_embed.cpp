// `vggt-edge bench embed --weights W [--config C] [--res 224] [--frames 17] [--pooling cls|mean]
// [--reference DIR]`: DINOv2 embedding time per frame from the checkpoint's aggregator.patch_embed
// (the selection embedding), on random frames embedded as `select`/`reconstruct` do (batches of the
// embedder's size). With --reference (a folder holding the official `vggt` package) the official
// PyTorch DINOv2-L runs next, in the same process tree, on as many frames of the same size with the
// same weights (tools/reference/official_dino.py), and the ratio is printed.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "cli/bench_util.h"
#include "cli/commands.h"
#include "select/embedder.h"
#include "vggt_edge/error.h"

namespace vge::cli {

namespace {

namespace fs = std::filesystem;

struct EmbedArgs {
  std::string weights, config, pooling = "cls", reference, python = "/usr/bin/python3";
  int res = 224, frames = 17, repeat = 1, threads = 0;
  bool json = false;
};

// tools/reference/official_dino.py beside this program's build folder (build/vggt-edge ->
// tools/), else in the source tree it was built from.
fs::path official_dino_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (const fs::path& root : {exe.parent_path().parent_path(), fs::path(VGGT_EDGE_SOURCE_DIR)}) {
    const fs::path p = root / "tools" / "reference" / "official_dino.py";
    if (fs::exists(p, ec)) return p;
  }
  throw Error("bench embed --reference: tools/reference/official_dino.py not found beside " + exe.string() +
              " or in " VGGT_EDGE_SOURCE_DIR);
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The official run's JSON line (its stderr passes through).
nlohmann::json run_official(const EmbedArgs& a, int batch, int threads) {
  const std::string cmd = quoted(a.python) + " " + quoted(official_dino_script().string()) + " --reference " +
                          quoted(a.reference) + " --weights " + quoted(a.weights) + " --frames " +
                          std::to_string(a.frames) + " --res " + std::to_string(a.res) + " --batch " +
                          std::to_string(batch) + " --threads " + std::to_string(threads) + " --repeat " +
                          std::to_string(a.repeat) + " --json";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw Error("bench embed --reference: cannot run " + a.python);
  std::string out;
  std::array<char, 4096> buf;
  while (size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int rc = pclose(p);
  if (rc != 0) throw Error("bench embed --reference: the official DINOv2 run failed (" + cmd + ")");
  try {
    return nlohmann::json::parse(out.substr(out.rfind('{')));
  } catch (const std::exception&) {
    throw Error("bench embed --reference: no result in the official run's output: " + out);
  }
}

void bench_embed(const EmbedArgs& a) {
  select::EmbedderOptions o{a.weights, select::parse_pooling(a.pooling), a.res, a.config};
  auto embedder = select::make_embedder(o);
  const int batch = int(std::max<int64_t>(1, embedder->batch_size()));
  std::vector<cv::Mat> frames;
  for (int i = 0; i < a.frames; ++i) {
    cv::Mat m(480, 640, CV_8UC3);
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
    frames.push_back(m);
  }
  const int64_t dim = embedder->dim();
  std::vector<float> out(size_t(a.frames) * dim);
  embedder->embed(std::span(frames).first(1), std::span(out).first(dim));  // warm-up: pipelines, weights
  auto embed_all = [&] {  // in the batches embed_frames uses
    for (int b = 0; b < a.frames; b += batch) {
      const int n = std::min(batch, a.frames - b);
      embedder->embed(std::span(frames).subspan(b, n), std::span(out).subspan(size_t(b) * dim, size_t(n) * dim));
    }
  };
  std::vector<double> t;
  for (int r = 0; r < a.repeat; ++r) t.push_back(time_s(embed_all));
  const double ours = median(t);
  nlohmann::json j{{"op", "embed"},      {"embedding", embedder->name()}, {"frames", a.frames},
                   {"batch", batch},     {"resolution", a.res},           {"seconds", ours},
                   {"ms_per_frame", ours / a.frames * 1e3}};
  embedder.reset();  // its device memory and weights, before the reference loads its own
  if (!a.reference.empty()) {
    const int threads = a.threads > 0 ? a.threads : int(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
    const nlohmann::json ref = run_official(a, batch, threads);
    j["reference"] = {{"name", "official DINOv2-L (PyTorch fp32, CPU)"}, {"torch", ref.value("torch", "")},
                      {"threads", threads}, {"seconds", ref["wall_s"]}, {"ms_per_frame", ref["ms_per_frame"]}};
    j["ratio_vs_reference"] = ours / ref["wall_s"].get<double>();
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("embed %s: %d frames (batches of %d), %.2f s, %.1f ms per frame (median of %d)\n",
              j["embedding"].get<std::string>().c_str(), a.frames, batch, ours, ours / a.frames * 1e3, a.repeat);
  if (j.contains("reference"))
    std::printf("  official DINOv2-L (PyTorch %s fp32, %d threads): %.2f s, %.1f ms per frame\n  ratio  : %.2fx the official time\n",
                j["reference"]["torch"].get<std::string>().c_str(), j["reference"]["threads"].get<int>(),
                j["reference"]["seconds"].get<double>(), j["reference"]["ms_per_frame"].get<double>(),
                j["ratio_vs_reference"].get<double>());
}

}  // namespace

void add_bench_embed(CLI::App* bench) {
  auto a = std::make_shared<EmbedArgs>();
  auto* cmd = bench->add_subcommand("embed", "DINOv2 selection embeddings: time per frame (optionally vs the official PyTorch)");
  cmd->add_option("--weights", a->weights, "VGGT checkpoint")->required();
  cmd->add_option("--config", a->config, "config.json (default VGGT-1B)");
  cmd->add_option("--res", a->res, "short side (multiple of 14: 224 or 518)");
  cmd->add_option("--frames", a->frames, "frames embedded (in the embedder's batches)")->check(CLI::PositiveNumber);
  cmd->add_option("--repeat", a->repeat, "timed repetitions")->check(CLI::PositiveNumber);
  cmd->add_option("--pooling", a->pooling, "cls | mean");
  cmd->add_option("--reference", a->reference,
                  "folder holding the official `vggt` package: also time its DINOv2-L (fp32 checkpoints)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--python", a->python, "python with torch for --reference")->capture_default_str();
  cmd->add_option("--threads", a->threads, "threads of the reference (default: all cores)");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_embed(*a); });
}

}  // namespace vge::cli
