#pragma once
// `vggt-edge demo`: what the project does, on the sample sequence shipped in
// data/demo/ (TUM fr3/long_office_household, 17 frames with motion-capture ground truth):
//   selection/   each of uniform, random, kmeans, kcenter picks K frames (weight-free
//                embedding); <strategy>.png is its contact sheet, <strategy>.json its choice
//   coverage/    how well each choice covers all cameras, from the ground-truth poses
//                (eval/coverage.h): coverage.csv at K, and the sweep over subset sizes
//                (results.csv, coverage_radius.png, coverage_mean.png)
//   reconstruction/  only when weights are found: `reconstruct` on kcenter's frames, with
//                the ATE against the ground truth (eval.json, trajectory_plot.png)
//   demo.json    the summary (written last: it marks a finished demo folder)
// Without weights everything but the reconstruction runs in seconds; the summary says
// how to get the weights.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/reconstruct.h"

namespace vge {
class Context;
}

namespace vge::pipeline {

struct DemoOptions {
  std::filesystem::path data;     // a TUM/ETH3D folder with groundtruth.txt
  std::filesystem::path out = "vggt-edge-demo";
  std::string weights;            // --weights (else VGGT_EDGE_WEIGHTS, else the cache path)
  std::filesystem::path config;   // for non-1B weights (the tiny test model)
  int64_t select_k = 6;           // frames each strategy picks
  // Frames the model sees: 4, so that at least 3 have ground truth (a Sim(3) ATE needs 3; the
  // shipped sequence has one frame without) whichever kcenter picks.
  int64_t reconstruct_frames = 4;
  int target_size = 518;
  bool overwrite = false;         // replace an earlier demo folder (only one: demo.json marks it)
};

struct DemoCallbacks {
  std::function<void(const std::string& line)> say;  // one line of narration
  ReconstructCallbacks reconstruct;
};

struct DemoResult {
  std::filesystem::path out;
  nlohmann::json summary;  // demo.json
};

// ctx: the device (null: one is created when needed; selection falls back to the CPU without one).
DemoResult run_demo(const DemoOptions& options, const DemoCallbacks& callbacks = {}, Context* ctx = nullptr);

}  // namespace vge::pipeline
