// `vggt-edge bench embed --weights W [--config C] [--res 224] [--frames 8] [--pooling cls|mean]`:
// DINOv2 embedding time per frame from the checkpoint's aggregator.patch_embed (the
// selection embedding), on random frames.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "cli/bench_util.h"
#include "cli/commands.h"
#include "select/embedder.h"

namespace vge::cli {

namespace {

struct EmbedArgs {
  std::string weights, config, pooling = "cls";
  int res = 224, frames = 8, repeat = 2;
  bool json = false;
};

void bench_embed(const EmbedArgs& a) {
  select::EmbedderOptions o{a.weights, select::parse_pooling(a.pooling), a.res, a.config};
  auto embedder = select::make_embedder(o);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < a.frames; ++i) {
    cv::Mat m(a.res * 3 / 4 > 14 ? 480 : a.res, 640, CV_8UC3);
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
    frames.push_back(m);
  }
  std::vector<float> out(size_t(a.frames) * embedder->dim());
  embedder->embed(std::span(frames).first(1), std::span(out).first(embedder->dim()));  // warm-up: pipelines, weights
  std::vector<double> t;
  for (int r = 0; r < a.repeat; ++r) t.push_back(time_s([&] { embedder->embed(frames, out); }));
  const double per_frame = median(t) / a.frames;
  if (a.json) {
    std::cout << nlohmann::json{{"op", "embed"}, {"embedding", embedder->name()}, {"frames", a.frames},
                                {"resolution", a.res}, {"ms_per_frame", per_frame * 1e3}}
                     .dump(2)
              << "\n";
    return;
  }
  std::printf("embed %s: %d frames, %.1f ms per frame (median of %d)\n", embedder->name().c_str(), a.frames,
              per_frame * 1e3, a.repeat);
}

}  // namespace

void add_bench_embed(CLI::App* bench) {
  auto a = std::make_shared<EmbedArgs>();
  auto* cmd = bench->add_subcommand("embed", "DINOv2 selection embeddings: time per frame");
  cmd->add_option("--weights", a->weights, "VGGT checkpoint")->required()->check(CLI::ExistingFile);
  cmd->add_option("--config", a->config, "config.json (default VGGT-1B)")->check(CLI::ExistingFile);
  cmd->add_option("--res", a->res, "short side (multiple of 14: 224 or 518)");
  cmd->add_option("--frames", a->frames, "frames per batch")->check(CLI::PositiveNumber);
  cmd->add_option("--repeat", a->repeat, "timed repetitions")->check(CLI::PositiveNumber);
  cmd->add_option("--pooling", a->pooling, "cls | mean");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { bench_embed(*a); });
}

}  // namespace vge::cli
