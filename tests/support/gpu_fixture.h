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
#include "support/scoped_kernel_options.h"

namespace vge::test {

// The binary's context, created on first use.
Context& context();

// Deterministic data: the seed is logged in the test's output.
std::vector<float> random_floats(size_t n, uint32_t seed, float lo = -1.f, float hi = 1.f);

// A tensor with sentinel guard regions before and after it: catches writes out
// of bounds. The view has the requested shape; check_guards() verifies the rest.
// F32 or F16 (init rounded to fp16 as f32_to_f16 does, to_host() widens back to fp32).
class GuardedTensor {
 public:
  static constexpr size_t kGuardFloats = 256;  // 1 KiB: keeps the view's offset aligned on every device
  GuardedTensor(Context& ctx, Shape shape, const std::vector<float>* init = nullptr, DType dtype = DType::F32);
  TensorView view() const;
  operator TensorView() const { return view(); }  // NOLINT
  std::vector<float> to_host() const;
  // Number of guard elements (floats, or halves for F16) that no longer hold the sentinel.
  size_t corrupted_guards() const;

 private:
  size_t guard_elems() const { return kGuardFloats * 4 / dtype_size(dtype_); }
  Context& ctx_;
  Shape shape_;
  DType dtype_;
  Buffer buffer_;
};

struct ErrorStats {
  double max_abs = 0;
  double max_ref = 0;  // max |want|
  double nmse = 0;     // sum (got-want)^2 / sum want^2
  size_t non_finite = 0;
};
ErrorStats compare(const std::vector<float>& got, const std::vector<float>& want);

// Fails the test (with the stats and the test's seed) unless every value is finite and within both bounds.
void expect_close(const std::vector<float>& got, const std::vector<float>& want, double max_abs_tol,
                  double nmse_tol, const std::string& what);

// A fixed seed derived from the current test's full name: recorded as a property and
// printed once per test ("[ seed     ] Suite.Name: N"), so ctest's output of a failure shows it.
uint32_t test_seed();

}  // namespace vge::test
