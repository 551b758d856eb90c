#pragma once
// Shared test support: one Vulkan context for the whole test binary (validation
// on via VGGT_EDGE_VALIDATE=1, checked after every test by test_main.cpp),
// seeded random data, guarded output tensors and error metrics.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"
#include "runtime/vk_check.h"

namespace vge::test {

// The binary's context, created on first use.
Context& context();

// Deterministic data: the seed is logged in the test's output.
std::vector<float> random_floats(size_t n, uint32_t seed, float lo = -1.f, float hi = 1.f);

// A tensor with sentinel guard regions before and after it: catches writes out
// of bounds. The view has the requested shape; check_guards() verifies the rest.
class GuardedTensor {
 public:
  static constexpr size_t kGuardFloats = 256;  // 1 KiB: keeps the view's offset aligned on every device
  GuardedTensor(Context& ctx, Shape shape, const std::vector<float>* init = nullptr);
  TensorView view() const;
  operator TensorView() const { return view(); }  // NOLINT
  std::vector<float> to_host() const;
  // Number of guard floats that no longer hold the sentinel.
  size_t corrupted_guards() const;

 private:
  Context& ctx_;
  Shape shape_;
  Buffer buffer_;
};

struct ErrorStats {
  double max_abs = 0;
  double max_ref = 0;  // max |want|
  double nmse = 0;     // sum (got-want)^2 / sum want^2
  size_t non_finite = 0;
};
ErrorStats compare(const std::vector<float>& got, const std::vector<float>& want);

// Fails the test (with the stats) unless every value is finite and within both bounds.
void expect_close(const std::vector<float>& got, const std::vector<float>& want, double max_abs_tol,
                  double nmse_tol, const std::string& what);

// A fixed seed derived from the current test's full name, logged once.
uint32_t test_seed();

}  // namespace vge::test
