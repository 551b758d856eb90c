#include "profile/report_text.h"

#include <cmath>
#include <string>

namespace vge::profile {

namespace {

std::string roof_cells(const OpStats& s, const Roof& roof) {
  const RoofPlacement p = place_on_roof(s.flops, s.bytes, s.total_us / double(std::max<int64_t>(s.count, 1)), roof);
  char ai[16], buf[64];
  if (std::isfinite(p.intensity)) std::snprintf(ai, sizeof ai, "%.3g", p.intensity);
  else std::snprintf(ai, sizeof ai, "inf");
  if (!roof.valid()) {
    std::snprintf(buf, sizeof buf, "%7s", ai);
  } else {
    std::snprintf(buf, sizeof buf, "%7s  %-7s %5.1f%%", ai, p.memory_bound ? "memory" : "compute", 100.0 * p.fraction);
  }
  return buf;
}

void print_rows(std::FILE* out, const std::vector<OpStats>& rows, const Roof& roof, int repeats, size_t top,
                bool with_shape) {
  std::fprintf(out, "  %-18s %-26s %7s %10s %6s %10s %10s %10s %9s %8s %8s %7s  %-7s %6s\n", "op",
               with_shape ? "shape" : "", "count", "ms/run", "share", "median us", "min us", "max us", "+gap ms",
               "GFLOP/s", "GB/s", "FLOP/B", "bound", "roof");
  for (size_t i = 0; i < rows.size() && i < top; ++i) {
    const OpStats& s = rows[i];
    std::fprintf(out, "  %-18s %-26s %7lld %10.3f %5.1f%% %10.1f %10.1f %10.1f %9.3f %8.2f %8.2f %s\n", s.op.c_str(),
                 s.shape.c_str(), (long long)(s.count / repeats), s.total_us / repeats * 1e-3, 100.0 * s.share,
                 s.median_us, s.min_us, s.max_us, s.gap_us / repeats * 1e-3, s.gflops(), s.gbps(),
                 roof_cells(s, roof).c_str());
  }
  if (rows.size() > top) std::fprintf(out, "  ... %zu more (--top)\n", rows.size() - top);
}

}  // namespace

void print_roof(std::FILE* out, const Roof& roof) {
  std::fprintf(out, "roof: %.2f GFLOP/s fp32 FMA (%s), %.2f GB/s (%s), ridge %.2f FLOP/byte\n", roof.fma_gflops,
               roof.fma_variant.c_str(), roof.bandwidth_gbps, roof.bandwidth_variant.c_str(), roof.ridge());
  for (const auto& m : roof.measurements)
    std::fprintf(out, "  %-9s %-28s %10.2f %s  (%.0f µs)\n", m.kind.c_str(), m.variant.c_str(), m.value,
                 m.kind == "fma" ? "GFLOP/s" : "GB/s   ", m.us);
}

void print_profile(std::FILE* out, const Profile& p, size_t top) {
  std::fprintf(out, "profile of %s on %s (%s): %d warm-up, %d timed run(s)\n", p.workload.dump().c_str(),
               p.device.c_str(), p.driver.c_str(), p.warmup, p.repeats);
  std::fprintf(out, "  timestamps: %.3g ns period, %u valid bits, one queue\n", p.timestamp_period_ns, p.timestamp_valid_bits);
  std::fprintf(out, "  GPU time %.3f ms/run in %lld dispatches/run; host wall %.3f s/run\n", p.gpu_us_per_run() * 1e-3,
               (long long)(p.timing.dispatches / p.repeats), p.host_seconds);
  std::fprintf(out, "  timing check: dispatch sum %.3f ms = %.1f%% of the GPU wall (first begin -> last end of %lld "
               "submissions) %.3f ms; launch gaps %.3f ms (%.1f us/dispatch: barrier, binds, timestamps) bring it to %.1f%%\n",
               p.timing.dispatch_sum_us * 1e-3, 100.0 * p.timing.ratio(), (long long)p.timing.submissions,
               p.timing.span_sum_us * 1e-3, p.timing.gap_sum_us * 1e-3,
               p.timing.gap_sum_us / double(std::max<int64_t>(p.timing.dispatches - p.timing.submissions, 1)),
               100.0 * p.timing.covered());
  if (p.run_timing.size() > 1) {
    std::fprintf(out, "  dispatch sum / GPU wall per run:");
    for (const auto& t : p.run_timing) std::fprintf(out, " %.1f%%", 100.0 * t.ratio());
    std::fprintf(out, "\n");
  }
  for (const auto& s : p.stages) std::fprintf(out, "  host stage %-14s %10.3f s\n", s.name.c_str(), s.seconds);
  std::fprintf(out, "by op and shape (top %zu of %zu):\n", std::min(top, p.ops.size()), p.ops.size());
  print_rows(out, p.ops, p.roof, p.repeats, top, true);
  std::fprintf(out, "by op:\n");
  print_rows(out, p.by_op, p.roof, p.repeats, p.by_op.size(), false);
}

void print_comparison(std::FILE* out, const Comparison& c, const std::string& baseline_name, size_t top) {
  auto row = [&](const Speedup& s) {
    char sp[32];
    if (s.speedup() > 0) std::snprintf(sp, sizeof sp, "%8.3fx", s.speedup());
    else std::snprintf(sp, sizeof sp, "%9s", s.baseline_us > 0 ? "gone" : "new");
    std::fprintf(out, "  %-18s %-26s %12.3f %12.3f %s\n", s.op.c_str(), s.shape.c_str(), s.baseline_us * 1e-3,
                 s.current_us * 1e-3, sp);
  };
  std::fprintf(out, "compared with %s (speed-up = baseline / this, per run):\n", baseline_name.c_str());
  std::fprintf(out, "  %-18s %-26s %12s %12s %9s\n", "op", "", "baseline ms", "this ms", "speed-up");
  row(c.total);
  for (const auto& s : c.by_op) row(s);
  std::fprintf(out, "  by op and shape (top %zu of %zu):\n", std::min(top, c.by_shape.size()), c.by_shape.size());
  for (size_t i = 0; i < c.by_shape.size() && i < top; ++i) row(c.by_shape[i]);
}

}  // namespace vge::profile
