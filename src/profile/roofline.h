#pragma once
// The device's roof: peak fp32 FMA throughput and streaming memory bandwidth, measured by
// compute-shader microbenchmarks (shaders/roof_fma.comp, shaders/roof_bandwidth.comp) in a
// CPU-style geometry (one subgroup per workgroup: llvmpipe) and a GPU-style one (256
// invocations per workgroup); the best of each is the roof. An op's place under it:
// arithmetic intensity (FLOP/byte) against the ridge point (peak / bandwidth) says whether
// it is compute- or memory-bound, and its speed over the attainable one is its fraction.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace vge {
class Context;
}

namespace vge::profile {

// Mirrors the push blocks of the roof shaders.
struct RoofFmaPush {
  uint32_t iters;
  float a;
  float b;
};
static_assert(sizeof(RoofFmaPush) <= 128);
struct RoofBandwidthPush {
  uint32_t n4;         // vec4s in all
  uint32_t per_group;  // vec4s per workgroup (one contiguous block each)
};
static_assert(sizeof(RoofBandwidthPush) <= 128);

// One microbenchmark variant's best repetition.
struct RoofMeasurement {
  std::string kind;     // "fma" (value in GFLOP/s) or "bandwidth" (GB/s)
  std::string variant;  // e.g. "subgroup-wg x8 chains", "copy gpu-wg texel"
  double value = 0;
  double us = 0;        // duration of the best repetition
};

struct Roof {
  double fma_gflops = 0;
  std::string fma_variant;
  double bandwidth_gbps = 0;
  std::string bandwidth_variant;
  std::vector<RoofMeasurement> measurements;  // every variant tried

  bool valid() const { return fma_gflops > 0 && bandwidth_gbps > 0; }
  // FLOP per byte at which the two roofs meet.
  double ridge() const { return valid() ? fma_gflops / bandwidth_gbps : 0; }
};

struct RoofOptions {
  double target_ms = 40;        // each timed dispatch runs about this long (µs timestamp resolution)
  int repeats = 3;              // best of
  uint64_t stream_bytes = 0;    // bandwidth buffer; 0: min(maxStorageBufferRange, 256 MiB)
};

Roof measure_roof(Context& ctx, const RoofOptions& options = {});

// Where an op with these totals sits under the roof.
struct RoofPlacement {
  double intensity = 0;          // FLOP / byte (infinite when bytes = 0)
  double attainable_gflops = 0;  // min(peak, intensity · bandwidth)
  double fraction = 0;           // achieved / attainable (memory-bound ops: achieved GB/s / bandwidth)
  bool memory_bound = false;     // intensity below the ridge point
};
RoofPlacement place_on_roof(double flops, double bytes, double us, const Roof& roof);

nlohmann::json to_json(const Roof& roof);
Roof roof_from_json(const nlohmann::json& j);

}  // namespace vge::profile
