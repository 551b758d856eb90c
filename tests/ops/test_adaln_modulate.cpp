// The camera head's adaLN modulation (shaders/adaln_modulate.comp) vs its CPU definition.
#include <gtest/gtest.h>

#include "ops/adaln_modulate.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(Adaln, ModulateMatchesReference) {
  Context& ctx = context();
  const int64_t rows = 3, C = 129;
  auto x = random_floats(rows * C, test_seed(), -3, 3), m = random_floats(rows * 3 * C, test_seed() + 1);
  GuardedTensor tx(ctx, {rows, C}, &x), tm(ctx, {rows, 3 * C}, &m), ty(ctx, {rows, C});
  Recorder rec(ctx);
  ops::adaln_modulate(rec, tx, tm, 1e-6f, ty);
  rec.run();
  std::vector<float> want(rows * C);
  ref::adaln_modulate(x, m, rows, C, 1e-6f, want);
  expect_close(ty.to_host(), want, 1e-5, 1e-12, "adaln");
}

}  // namespace
}  // namespace vge::test
