#include "support/gpu_fixture.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>

namespace vge::test {

namespace {
std::unique_ptr<Context> g_context;
constexpr uint32_t kSentinelBits = 0x7fc0beefu;  // a quiet NaN no kernel produces
}  // namespace

Context& context() {
  if (!g_context) g_context = std::make_unique<Context>();
  return *g_context;
}

void destroy_context() { g_context.reset(); }
bool has_context() { return g_context != nullptr; }

std::vector<float> random_floats(size_t n, uint32_t seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

GuardedTensor::GuardedTensor(Context& ctx, Shape shape, const std::vector<float>* init)
    : ctx_(ctx), shape_(std::move(shape)) {
  const size_t n = size_t(numel(shape_));
  std::vector<float> host(n + 2 * kGuardFloats);
  float sentinel;
  std::memcpy(&sentinel, &kSentinelBits, 4);
  std::fill(host.begin(), host.end(), sentinel);
  if (init) std::copy(init->begin(), init->end(), host.begin() + kGuardFloats);
  else std::fill(host.begin() + kGuardFloats, host.begin() + kGuardFloats + n, 0.0f);
  buffer_ = ctx.allocate(host.size() * 4, "guarded test tensor");
  ctx.upload(buffer_.span(), host.data(), host.size() * 4);
}

TensorView GuardedTensor::view() const {
  const size_t n = size_t(numel(shape_));
  return TensorView{buffer_.span(kGuardFloats * 4, std::max<size_t>(n, 1) * 4), shape_, DType::F32};
}

std::vector<float> GuardedTensor::to_host() const {
  std::vector<float> out(size_t(numel(shape_)));
  ctx_.download(view().span, out.data(), out.size() * 4);
  return out;
}

size_t GuardedTensor::corrupted_guards() const {
  const size_t n = size_t(numel(shape_));
  std::vector<uint32_t> host(n + 2 * kGuardFloats);
  ctx_.download(buffer_.span(), host.data(), host.size() * 4);
  size_t bad = 0;
  for (size_t i = 0; i < kGuardFloats; ++i) {
    bad += host[i] != kSentinelBits;
    bad += host[kGuardFloats + n + i] != kSentinelBits;
  }
  return bad;
}

ErrorStats compare(const std::vector<float>& got, const std::vector<float>& want) {
  ErrorStats s;
  double num = 0, den = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    if (!std::isfinite(got[i])) {
      ++s.non_finite;
      continue;
    }
    const double d = double(got[i]) - want[i];
    s.max_abs = std::max(s.max_abs, std::fabs(d));
    s.max_ref = std::max(s.max_ref, std::fabs(double(want[i])));
    num += d * d;
    den += double(want[i]) * want[i];
  }
  s.nmse = den > 0 ? num / den : num;
  return s;
}

void expect_close(const std::vector<float>& got, const std::vector<float>& want, double max_abs_tol,
                  double nmse_tol, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  const ErrorStats s = compare(got, want);
  EXPECT_EQ(s.non_finite, 0u) << what << ": NaN/Inf in the output";
  EXPECT_LE(s.max_abs, max_abs_tol) << what << ": max |got-want| (max |want| = " << s.max_ref << ")";
  EXPECT_LE(s.nmse, nmse_tol) << what << ": NMSE";
}

uint32_t test_seed() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  const uint32_t seed = static_cast<uint32_t>(std::hash<std::string>{}(name) & 0x7fffffff);
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

}  // namespace vge::test
