#include "support/gpu_fixture.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>

namespace vge::test {

namespace {
std::unique_ptr<Context> g_context;
constexpr uint32_t kSentinelBits = 0x7fc0beefu;  // a quiet NaN no kernel produces
constexpr uint16_t kSentinelBits16 = 0x7ebeu;     // its fp16 counterpart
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

GuardedTensor::GuardedTensor(Context& ctx, Shape shape, const std::vector<float>* init, DType dtype)
    : ctx_(ctx), shape_(std::move(shape)), dtype_(dtype) {
  if (dtype_ != DType::F32 && dtype_ != DType::F16) throw Error("GuardedTensor: F32 or F16 only");
  const size_t n = size_t(numel(shape_)), g = guard_elems();
  if (dtype_ == DType::F16) {
    std::vector<uint16_t> host(n + 2 * g, kSentinelBits16);
    for (size_t i = 0; i < n; ++i) host[g + i] = init ? f32_to_f16((*init)[i]) : 0;
    buffer_ = ctx.allocate(host.size() * 2, "guarded test tensor");
    ctx.upload(buffer_.span(), host.data(), host.size() * 2);
    return;
  }
  std::vector<float> host(n + 2 * g);
  float sentinel;
  std::memcpy(&sentinel, &kSentinelBits, 4);
  std::fill(host.begin(), host.end(), sentinel);
  if (init) std::copy(init->begin(), init->end(), host.begin() + g);
  else std::fill(host.begin() + g, host.begin() + g + n, 0.0f);
  buffer_ = ctx.allocate(host.size() * 4, "guarded test tensor");
  ctx.upload(buffer_.span(), host.data(), host.size() * 4);
}

TensorView GuardedTensor::view() const {
  const size_t n = size_t(numel(shape_)), es = dtype_size(dtype_);
  return TensorView{buffer_.span(guard_elems() * es, std::max<size_t>(n, 1) * es), shape_, dtype_};
}

std::vector<float> GuardedTensor::to_host() const {
  std::vector<float> out(size_t(numel(shape_)));
  if (dtype_ == DType::F16) {
    std::vector<uint16_t> h(out.size());
    ctx_.download(view().span, h.data(), h.size() * 2);
    for (size_t i = 0; i < h.size(); ++i) out[i] = f16_to_f32(h[i]);
    return out;
  }
  ctx_.download(view().span, out.data(), out.size() * 4);
  return out;
}

size_t GuardedTensor::corrupted_guards() const {
  const size_t n = size_t(numel(shape_)), g = guard_elems();
  size_t bad = 0;
  auto count = [&](auto sentinel) {
    std::vector<decltype(sentinel)> host(n + 2 * g);
    ctx_.download(buffer_.span(), host.data(), host.size() * sizeof(sentinel));
    for (size_t i = 0; i < g; ++i) {
      bad += host[i] != sentinel;
      bad += host[g + n + i] != sentinel;
    }
  };
  if (dtype_ == DType::F16) count(kSentinelBits16);
  else count(kSentinelBits);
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

namespace {
// The current test's full name ("" outside a test) and its seed.
std::string current_test_name() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return info ? std::string(info->test_suite_name()) + "." + info->name() : std::string();
}
uint32_t seed_of(const std::string& name) {
  return static_cast<uint32_t>(std::hash<std::string>{}(name) & 0x7fffffff);
}
}  // namespace

void expect_close(const std::vector<float>& got, const std::vector<float>& want, double max_abs_tol,
                  double nmse_tol, const std::string& what) {
  // The seed in every failure message: enough to reproduce the inputs (test_seed() + offsets).
  const std::string seed = " [test seed " + std::to_string(seed_of(current_test_name())) + "]";
  ASSERT_EQ(got.size(), want.size()) << what << seed;
  const ErrorStats s = compare(got, want);
  EXPECT_EQ(s.non_finite, 0u) << what << ": NaN/Inf in the output" << seed;
  EXPECT_LE(s.max_abs, max_abs_tol) << what << ": max |got-want| (max |want| = " << s.max_ref << ")" << seed;
  EXPECT_LE(s.nmse, nmse_tol) << what << ": NMSE" << seed;
}

uint32_t test_seed() {
  static std::string logged;  // one line per test, however often it asks
  const std::string name = current_test_name();
  const uint32_t seed = seed_of(name);
  if (name != logged) {
    logged = name;
    ::testing::Test::RecordProperty("seed", std::to_string(seed));
    std::printf("[ seed     ] %s: %u\n", name.c_str(), seed);
    std::fflush(stdout);
  }
  return seed;
}

}  // namespace vge::test
