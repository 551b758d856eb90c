#include "select/select.h"

#include "select/kmeans.h"
#include "select/online_kcenter.h"
#include "select/sampling.h"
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

namespace {

void run_online(const Embeddings& e, const SelectOptions& o, Context* ctx, SelectionResult& r) {
  OnlineKCenter online(r.k, e.dim);
  for (int64_t i = 0; i < e.n; ++i) online.add(e.row(i));
  const auto res = online.finish();
  r.indices = res.indices;
  // The same frames offline, for comparison (the issue asks for both radii side by side).
  KCenterOptions off{r.k, o.first, o.seed};
  const KCenterResult offline = select_kcenter(e, off, ctx);
  r.objective_name = "covering_radius";
  r.details = {{"kept_by_doubling", res.kept},
               {"radius_bound", res.radius_bound},
               {"optimum_lower_bound", res.lower_bound},
               {"merges", res.merges},
               {"peak_embeddings_held", res.peak_held},
               {"offline_kcenter_radius", offline.radius},
               {"offline_backend", offline.backend}};
}

}  // namespace

SelectionResult select_frames(const Embeddings& e, const SelectOptions& o, Context* ctx) {
  validate(e, "embeddings");
  if (e.n == 0) throw Error("no frames to select from");
  if (o.k <= 0) throw UsageError("--k " + std::to_string(o.k) + ": k must be at least 1");
  SelectionResult r;
  r.strategy = o.strategy;
  r.k_requested = o.k;
  r.k = std::min(o.k, e.n);
  if (o.k > e.n)
    r.warnings.push_back("--k " + std::to_string(o.k) + " is more than the " + std::to_string(e.n) +
                         " frames: selecting all " + std::to_string(e.n));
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
      const auto kc = select_kcenter(e, {r.k, o.first, o.seed}, ctx);
      r.indices = kc.indices;
      kcenter_radius = kc.radius;
      r.objective_name = "covering_radius";
      r.details = {{"first", first_centre_name(o.first)}, {"order", kc.order}, {"backend", kc.backend}};
      if (kc.gpu_ms >= 0) r.details["gpu_ms"] = kc.gpu_ms;
      break;
    }
    case Strategy::OnlineKCenter:
      run_online(e, o, ctx, r);
      break;
  }
  // k-center's traversal already knows its radius (the GPU's in float, ~1e-6 relative);
  // the others are measured here in double, O(n k D).
  r.covering_radius = kcenter_radius >= 0 ? kcenter_radius : covering_radius(e, r.indices);
  if (r.objective_name == "covering_radius") r.objective = r.covering_radius;
  return r;
}

}  // namespace vge::select
