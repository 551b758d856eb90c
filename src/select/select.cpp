#include "select/select.h"

#include <algorithm>

#include "select/kmeans.h"
#include "select/online_kcenter.h"
#include "select/sampling.h"
#include "select/sequence_path.h"
#include "vggt_edge/error.h"

namespace vge::select {

Strategy parse_strategy(const std::string& s) {
  if (s == "uniform") return Strategy::Uniform;
  if (s == "random") return Strategy::Random;
  if (s == "kmeans") return Strategy::KMeans;
  if (s == "kcenter") return Strategy::KCenter;
  if (s == "online-kcenter") return Strategy::OnlineKCenter;
  throw UsageError("--strategy " + s + ": expected uniform, random, kmeans, kcenter or online-kcenter");
}

const char* strategy_name(Strategy s) {
  switch (s) {
    case Strategy::Uniform: return "uniform";
    case Strategy::Random: return "random";
    case Strategy::KMeans: return "kmeans";
    case Strategy::KCenter: return "kcenter";
    case Strategy::OnlineKCenter: return "online-kcenter";
  }
  return "?";
}

Metric parse_metric(const std::string& s) {
  if (s == "path") return Metric::Path;
  if (s == "embedding") return Metric::Embedding;
  throw UsageError("--metric " + s + ": expected path or embedding");
}

const char* metric_name(Metric m) { return m == Metric::Path ? "path" : "embedding"; }

StrategySpec parse_strategy_spec(const std::string& s) {
  const auto colon = s.find(':');
  StrategySpec spec{parse_strategy(s.substr(0, colon)), Metric::Path};
  if (colon == std::string::npos) return spec;
  if (spec.strategy != Strategy::KCenter && spec.strategy != Strategy::OnlineKCenter)
    throw UsageError("strategy " + s + ": only kcenter and online-kcenter take a metric");
  spec.metric = parse_metric(s.substr(colon + 1));
  return spec;
}

namespace {

// Online k-center over the frames in order. On the path, a sketch of the path (no
// embeddings but the last; select/sequence_path.h); on the embedding, the doubling
// algorithm (at most 2k+1 embeddings; select/online_kcenter.h).
void run_online(const Embeddings& e, std::span<const double> path, const SelectOptions& o, Context* ctx,
                SelectionResult& r) {
  r.details = {{"metric", metric_name(o.metric)}};
  if (o.metric == Metric::Path) {
    OnlinePathKCenter online(r.k);
    PathWalker walker;  // a live stream's path coordinate: one embedding of state
    for (int64_t i = 0; i < e.n; ++i) online.add(walker.add(e.row(i)));
    r.indices = online.finish();
    r.objective_name = "path_radius";
    r.details["sketch_frames"] = online.held();
    // The same frames offline, for comparison.
    r.details["offline_kcenter_path_radius"] = kcenter_on_path(path, r.k).radius;
    return;
  }
  OnlineKCenter online(r.k, e.dim);
  for (int64_t i = 0; i < e.n; ++i) online.add(e.row(i));
  const auto res = online.finish();
  r.indices = res.indices;
  r.objective_name = "covering_radius";
  r.details.update({{"held_centres", res.kept},
                    {"core_centres", res.core},
                    {"radius_bound", res.radius_bound},
                    {"optimum_lower_bound", res.lower_bound},
                    {"worst_case_ratio", res.worst_case_ratio},
                    {"merges", res.merges},
                    {"peak_embeddings_held", res.peak_held}});
  const KCenterResult offline = select_kcenter(e, {r.k, o.first, o.seed}, ctx);
  r.details["offline_kcenter_radius"] = offline.radius;
  r.details["offline_backend"] = offline.backend;
}

// Longest run of consecutive frames none of which is chosen.
int64_t max_gap(int64_t n, const std::vector<int64_t>& chosen) {
  int64_t gap = 0, previous = -1;
  for (int64_t c : chosen) gap = std::max(gap, c - previous - 1), previous = c;
  return std::max(gap, n - 1 - previous);
}

}  // namespace

SelectionResult select_frames(const Embeddings& e, const SelectOptions& o, Context* ctx) {
  validate(e, "embeddings");
  if (e.n == 0) throw Error("no frames to select from");
  if (o.k <= 0) throw UsageError("--frames " + std::to_string(o.k) + ": must be at least 1");
  SelectionResult r;
  r.strategy = o.strategy;
  r.k_requested = o.k;
  r.k = std::min(o.k, e.n);
  if (o.k > e.n)
    r.warnings.push_back("--frames " + std::to_string(o.k) + " is more than the " + std::to_string(e.n) +
                         " frames: selecting all " + std::to_string(e.n));
  // Every strategy reports its path radius too, so the coordinates are computed once, here.
  const std::vector<double> path = path_coordinates(e);
  double kcenter_radius = -1;
  switch (o.strategy) {
    case Strategy::Uniform:
      r.indices = select_uniform(e.n, r.k);
      break;
    case Strategy::Random:
      r.indices = select_random(e.n, r.k, o.seed);
      r.details = {{"seed", o.seed}};
      break;
    case Strategy::KMeans: {
      const auto km = select_kmeans(e, {r.k, o.seed, o.max_iters});
      r.indices = km.indices;
      r.objective_name = "inertia";
      r.objective = km.inertia;
      r.details = {{"seed", o.seed}, {"iterations", km.iterations}, {"converged", km.converged}};
      if (!km.converged)
        r.warnings.push_back("kmeans stopped at --max-iters " + std::to_string(o.max_iters) + " before converging");
      break;
    }
    case Strategy::KCenter: {
      if (o.metric == Metric::Path) {
        r.indices = kcenter_on_path(path, r.k).indices;
        r.objective_name = "path_radius";
        r.details = {{"metric", "path"}, {"solver", "exact (1-D)"}};
        break;
      }
      const auto kc = select_kcenter(e, {r.k, o.first, o.seed}, ctx);
      r.indices = kc.indices;
      kcenter_radius = kc.radius;
      r.objective_name = "covering_radius";
      r.details = {{"metric", "embedding"},
                   {"first", first_centre_name(o.first)},
                   {"order", kc.order},
                   {"backend", kc.backend}};
      if (kc.gpu_ms >= 0) r.details["gpu_ms"] = kc.gpu_ms;
      break;
    }
    case Strategy::OnlineKCenter:
      run_online(e, path, o, ctx, r);
      break;
  }
  // k-center's traversal already knows its radius (the GPU's in float, ~1e-6 relative);
  // the others are measured here in double, O(n k D).
  r.covering_radius = kcenter_radius >= 0 ? kcenter_radius : covering_radius(e, r.indices);
  path_coverage(path, r.indices, &r.path_radius, &r.path_mean);
  r.max_gap_frames = max_gap(e.n, r.indices);
  if (r.objective_name == "covering_radius") r.objective = r.covering_radius;
  if (r.objective_name == "path_radius") r.objective = r.path_radius;
  return r;
}

}  // namespace vge::select
