// Token assembly (shaders/assemble_tokens.comp): special sets, then patch rows with the pos embed.
#include <gtest/gtest.h>

#include "ops/assemble_tokens.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

TEST(AssembleTokens, SpecialSetsThenPatchesWithPos) {
  Context& ctx = context();
  const int64_t F = 3, n_special = 5, patches = 7, C = 6, T = n_special + patches;
  const uint32_t seed = test_seed();
  // Source: frames of 9 rows where the patches start at row 2 (like DINO's output after cls + regs).
  const int64_t src_rows = 9;
  auto special = random_floats(2 * n_special * C, seed), src = random_floats(F * src_rows * C, seed + 1),
       pos = random_floats((1 + patches) * C, seed + 2);
  GuardedTensor sp(ctx, {2, n_special, C}, &special), s(ctx, {F, src_rows, C}, &src), po(ctx, {1 + patches, C}, &pos),
      out(ctx, {F, T, C});
  Recorder rec(ctx);
  const TensorView pv = po.view();
  ops::assemble_tokens(rec, sp, {s.view(), src_rows * C, 2 * C}, &pv, 1, out);
  rec.run();
  std::vector<float> want(F * T * C);
  for (int64_t f = 0; f < F; ++f)
    for (int64_t t = 0; t < T; ++t)
      for (int64_t c = 0; c < C; ++c)
        want[(f * T + t) * C + c] = t < n_special ? special[((f == 0 ? 0 : 1) * n_special + t) * C + c]
                                                  : src[f * src_rows * C + 2 * C + (t - n_special) * C + c] +
                                                        pos[(1 + t - n_special) * C + c];
  expect_close(out.to_host(), want, 0, 0, "assemble");
  EXPECT_EQ(out.corrupted_guards(), 0u);
}

}  // namespace
}  // namespace vge::test
