#pragma once
// Shared by the `bench` subcommands: timing statistics and random inputs.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

#include "runtime/recorder.h"

namespace CLI {
class App;
}

namespace vge::cli {

// `bench` sub-subcommands living in their own files (registered by cmd_bench.cpp).
void add_bench_gemm(CLI::App* bench);
void add_bench_attention(CLI::App* bench);
void add_bench_conv(CLI::App* bench);
void add_bench_model(CLI::App* bench);
void add_bench_embed(CLI::App* bench);

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Seconds taken by fn().
template <class Fn>
double time_s(Fn&& fn) {
  auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Median wall and GPU-timestamp seconds of `repeat` runs of once() (which records into rec and
// runs it), after one untimed warm-up run (pipeline compilation, first touch of memory).
struct DeviceTimes {
  double wall_s = 0, gpu_s = 0;
};
template <class Fn>
DeviceTimes time_on_device(Recorder& rec, int repeat, Fn&& once) {
  once();
  std::vector<double> wall, gpu;
  for (int i = 0; i < repeat; ++i) {
    wall.push_back(time_s(once));
    double us = 0;
    for (const auto& r : rec.records()) us += r.gpu_us;
    gpu.push_back(us * 1e-6);
  }
  return {median(wall), median(gpu)};
}

inline std::vector<float> random_floats(size_t n, uint32_t seed, float lo = -1.f, float hi = 1.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

}  // namespace vge::cli
