#pragma once
// One entry point for every strategy: validates k against the frames, runs the
// strategy and reports its objective next to a common yardstick (the covering radius
// of the chosen frames over all frames), so strategies can be compared.
//
// k rules (documented in `vggt-edge select --help`): k <= 0 and n = 0 are errors;
// k > n is clamped to n with a warning (the caller asked for "up to k": all frames).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "select/embeddings.h"
#include "select/kcenter.h"

namespace vge {
class Context;
}

namespace vge::select {

enum class Strategy { Uniform, Random, KMeans, KCenter, OnlineKCenter };
Strategy parse_strategy(const std::string& s);  // throws vge::Error naming the choices
const char* strategy_name(Strategy s);

// The distance k-center and online k-center cover (select/sequence_path.h): `path`, the
// embedding's path length along the sequence (the default: frames are a sequence), or
// `embedding`, the plain distance between embeddings (for unordered photo collections).
enum class Metric { Path, Embedding };
Metric parse_metric(const std::string& s);  // "path" | "embedding"
const char* metric_name(Metric m);

// "kcenter", "kcenter:embedding", "online-kcenter:path", ...: a strategy and, for the two
// k-centers, the metric (default path), so one sweep can compare both.
struct StrategySpec {
  Strategy strategy = Strategy::KCenter;
  Metric metric = Metric::Path;
};
StrategySpec parse_strategy_spec(const std::string& s);

struct SelectOptions {
  Strategy strategy = Strategy::KCenter;
  int64_t k = 0;
  uint64_t seed = 0;                        // random, kmeans, kcenter --first random
  Metric metric = Metric::Path;             // kcenter, online-kcenter
  FirstCentre first = FirstCentre::Frame0;  // kcenter on the embedding metric
  int max_iters = 100;                      // kmeans
};

struct SelectionResult {
  Strategy strategy = Strategy::KCenter;
  int64_t k_requested = 0;
  int64_t k = 0;                      // after clamping to n
  std::vector<int64_t> indices;       // ascending, k distinct frames
  double covering_radius = 0;         // max_i min_{c chosen} ||x_i - x_c||
  double path_radius = 0;             // the same in path distance (both objectives, always)
  double path_mean = 0;               // mean_i min_c |s_i - s_c|
  int64_t max_gap_frames = 0;         // most consecutive frames with no chosen frame among them
  std::string objective_name;         // "inertia", "covering_radius", ...
  double objective = 0;
  nlohmann::json details;             // strategy-specific figures (iterations, bounds, backend, ...)
  std::vector<std::string> warnings;  // also printed by the CLI
};

// ctx: the GPU for k-center distances (null: CPU).
SelectionResult select_frames(const Embeddings& e, const SelectOptions& options, Context* ctx);

}  // namespace vge::select
