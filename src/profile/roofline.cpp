#include "profile/roofline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "runtime/context.h"
#include "runtime/recorder.h"
#include "runtime/vk_check.h"

namespace vge::profile {

namespace {

constexpr uint32_t kRoofFmaUnroll = 4;  // FMA steps per loop trip in roof_fma.comp
constexpr uint32_t kGpuWorkgroup = 256;

// The two geometries every microbenchmark runs in (see the header comment).
struct Geometry {
  const char* name;
  uint32_t local;
};
std::vector<Geometry> geometries(const Context& ctx) {
  const uint32_t sg = std::max<uint32_t>(ctx.caps().subgroup_size, 1);
  std::vector<Geometry> g{{"subgroup-wg", sg}};
  if (ctx.caps().max_workgroup_invocations >= kGpuWorkgroup && kGpuWorkgroup != sg) g.push_back({"gpu-wg", kGpuWorkgroup});
  return g;
}

// Duration of one dispatch in its own submission: GPU timestamps when the queue has them
// (they exclude the submit), else the host's wall time around submit + wait.
template <class Push>
double time_one(Context& ctx, const Kernel& k, std::initializer_list<Binding> bindings, const Push& push,
                uint32_t groups) {
  Recorder rec(ctx);
  rec.dispatch(k, bindings, push, {groups}, {"roof", "", 0, 0});
  const auto t0 = std::chrono::steady_clock::now();
  rec.run();
  const double wall = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  const double gpu = rec.records().empty() ? -1 : rec.records().front().gpu_us;
  return gpu > 0 ? gpu : wall;
}

template <class Push>
double best_of(int repeats, Context& ctx, const Kernel& k, std::initializer_list<Binding> bindings,
               const Push& push, uint32_t groups) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < std::max(repeats, 1); ++i) best = std::min(best, time_one(ctx, k, bindings, push, groups));
  return best;
}

void measure_fma(Context& ctx, const RoofOptions& o, Roof& roof) {
  for (const Geometry& g : geometries(ctx)) {
    // Enough workgroups to fill every core of a GPU, and to balance llvmpipe's threads.
    const uint32_t groups = std::min<uint32_t>(g.local >= kGpuWorkgroup ? 8192 : 1024, ctx.caps().max_workgroup_count[0]);
    Buffer out = ctx.allocate(uint64_t(groups) * g.local * 16, "roof_fma result");
    for (uint32_t chains : {2u, 4u, 8u}) {
      if (g.local >= kGpuWorkgroup && chains == 2) continue;  // GPUs hide latency with warps, not chains
      const Kernel& k = ctx.kernel({"roof_fma", {BindingKind::Storage}, sizeof(RoofFmaPush), {g.local, chains},
                                    g.local == ctx.caps().subgroup_size ? g.local : 0});
      RoofFmaPush push{1, 0.999f, 0.001f};
      // llvmpipe compiles a pipeline's shader at its first dispatch, inside the timestamps:
      // that one is not a measurement. Then calibrate the loop count to about target_ms.
      time_one(ctx, k, {out.span()}, push, groups);
      double us = time_one(ctx, k, {out.span()}, push, groups);
      for (int step = 0; step < 8 && us < o.target_ms * 1e3 * 0.5; ++step) {
        const double scale = std::clamp(o.target_ms * 1e3 / std::max(us, 1.0), 2.0, 64.0);
        push.iters = uint32_t(std::min(double(push.iters) * scale, 1e8));
        us = time_one(ctx, k, {out.span()}, push, groups);
      }
      us = best_of(o.repeats, ctx, k, {out.span()}, push, groups);
      const double flops = double(groups) * g.local * chains * 4.0 * kRoofFmaUnroll * 2.0 * push.iters;
      RoofMeasurement m{"fma", std::string(g.name) + " x" + std::to_string(chains) + " chains", flops / us * 1e-3, us};
      roof.measurements.push_back(m);
      if (m.value > roof.fma_gflops) {
        roof.fma_gflops = m.value;
        roof.fma_variant = m.variant;
      }
    }
  }
}

void measure_bandwidth(Context& ctx, const RoofOptions& o, Roof& roof) {
  const auto& caps = ctx.caps();
  uint64_t bytes = o.stream_bytes ? o.stream_bytes : std::min<uint64_t>(caps.max_storage_buffer_range, 256ull << 20);
  bytes = std::min<uint64_t>(bytes, caps.max_storage_buffer_range) / 256 * 256;
  const uint32_t n4 = uint32_t(std::min<uint64_t>(bytes / 16, std::numeric_limits<uint32_t>::max()));
  if (n4 == 0) throw Error("roof: bandwidth buffer of " + std::to_string(bytes) + " bytes is too small");
  Buffer src = ctx.allocate(uint64_t(n4) * 16, "roof_bandwidth src");
  Buffer dst = ctx.allocate(uint64_t(n4) * 16, "roof_bandwidth dst");
  // Defined contents: reading uninitialised memory is legal but may hold denormals or NaNs.
  const std::vector<float> zeros(size_t(n4) * 4, 0.f);
  ctx.upload(src.span(), zeros.data(), uint64_t(n4) * 16);
  const bool texel_ok = n4 <= caps.max_texel_buffer_elements;
  for (const Geometry& g : geometries(ctx)) {
    // CPU style: a few hundred long contiguous blocks; GPU style: 16 vec4s per invocation.
    uint32_t per_group = g.local >= kGpuWorkgroup ? g.local * 16 : std::max<uint32_t>(n4 / 256, g.local);
    per_group = std::max<uint32_t>(per_group, (n4 + caps.max_workgroup_count[0] - 1) / caps.max_workgroup_count[0]);
    const uint32_t groups = (n4 + per_group - 1) / per_group;
    if (uint64_t(groups) * g.local > n4) continue;  // the read sums would not fit in dst
    const RoofBandwidthPush push{n4, per_group};
    for (bool texel : {false, true}) {
      if (texel && !texel_ok) continue;
      for (uint32_t mode : {0u, 1u}) {
        const BindingKind src_kind = texel ? BindingKind::UniformTexel : BindingKind::Storage;
        const Kernel& k = ctx.kernel({texel ? "roof_bandwidth_texel" : "roof_bandwidth",
                                      {src_kind, BindingKind::Storage}, sizeof(RoofBandwidthPush), {g.local, mode},
                                      g.local == caps.subgroup_size ? g.local : 0});
        const Binding sb = texel ? Binding(src.span(), VK_FORMAT_R32G32B32A32_SFLOAT) : Binding(src.span());
        const double us = best_of(o.repeats + 1, ctx, k, {sb, dst.span()}, push, groups);  // +1: first touch of dst
        const double moved = mode == 0 ? 32.0 * n4 : 16.0 * n4 + 16.0 * groups * g.local;
        RoofMeasurement m{"bandwidth", std::string(mode == 0 ? "copy " : "read ") + g.name + (texel ? " texel" : ""),
                          moved / us * 1e-3, us};
        roof.measurements.push_back(m);
        if (m.value > roof.bandwidth_gbps) {
          roof.bandwidth_gbps = m.value;
          roof.bandwidth_variant = m.variant;
        }
      }
    }
  }
}

}  // namespace

Roof measure_roof(Context& ctx, const RoofOptions& options) {
  Roof roof;
  measure_fma(ctx, options, roof);
  measure_bandwidth(ctx, options, roof);
  return roof;
}

RoofPlacement place_on_roof(double flops, double bytes, double us, const Roof& roof) {
  RoofPlacement p;
  p.intensity = bytes > 0 ? flops / bytes : std::numeric_limits<double>::infinity();
  if (!roof.valid() || us <= 0) return p;
  p.memory_bound = p.intensity < roof.ridge();
  p.attainable_gflops = p.memory_bound ? p.intensity * roof.bandwidth_gbps : roof.fma_gflops;
  if (flops > 0) {
    p.fraction = (flops / us * 1e-3) / p.attainable_gflops;
  } else {  // pure data movement (copies, im2col): bandwidth only
    p.fraction = (bytes / us * 1e-3) / roof.bandwidth_gbps;
  }
  return p;
}

nlohmann::json to_json(const Roof& roof) {
  nlohmann::json all = nlohmann::json::array();
  for (const auto& m : roof.measurements) all.push_back({{"kind", m.kind}, {"variant", m.variant}, {"value", m.value}, {"us", m.us}});
  return {{"fma_gflops", roof.fma_gflops}, {"fma_variant", roof.fma_variant},
          {"bandwidth_gbps", roof.bandwidth_gbps}, {"bandwidth_variant", roof.bandwidth_variant},
          {"ridge_flop_per_byte", roof.ridge()}, {"measurements", all}};
}

Roof roof_from_json(const nlohmann::json& j) {
  Roof r;
  r.fma_gflops = j.value("fma_gflops", 0.0);
  r.fma_variant = j.value("fma_variant", "");
  r.bandwidth_gbps = j.value("bandwidth_gbps", 0.0);
  r.bandwidth_variant = j.value("bandwidth_variant", "");
  for (const auto& m : j.value("measurements", nlohmann::json::array()))
    r.measurements.push_back({m.value("kind", ""), m.value("variant", ""), m.value("value", 0.0), m.value("us", 0.0)});
  return r;
}

}  // namespace vge::profile
