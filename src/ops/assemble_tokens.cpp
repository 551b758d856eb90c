#include "ops/assemble_tokens.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

void assemble_tokens(Recorder& rec, const TensorView& special, const TokenSource& src, const TensorView* pos,
                     int64_t pos_first, const TensorView& out) {
  require(out.shape.size() == 3 && special.shape.size() == 3, "assemble_tokens",
          "out must be [F, T, C] and special [sets, n, C]");
  const int64_t F = out.shape[0], T = out.shape[1], C = out.shape[2], n_special = special.shape[1];
  require(special.shape[2] == C && special.shape[0] >= 1 && n_special <= T, "assemble_tokens",
          "special " + shape_string(special.shape) + " does not fit out " + shape_string(out.shape));
  const int64_t last_src = src.first + (F - 1) * src.frame_stride + (T - n_special) * C;
  require(last_src <= src.data.numel(), "assemble_tokens", "patch rows reach past the source tensor");
  if (pos) require((pos_first + T - n_special) * C <= pos->numel(), "assemble_tokens", "pos embed too short");
  Context& ctx = rec.ctx();
  const Kernel& k = storage_kernel(ctx, "assemble_tokens", 4, sizeof(AssembleTokensPush), kLocal);
  const int64_t patches = T - n_special;
  const RowOperand pos_rows = pos ? RowOperand{"pos", *pos, pos_first * C, 0, patches * C} : whole("pos", special);
  for (const RowChunk& c : row_chunks(ctx, "assemble_tokens", F,
                                      {whole("special", special),
                                       RowOperand{"src", src.data, src.first, src.frame_stride, patches * C},
                                       pos_rows, rows_of("out", out.reshaped({F, T * C}))})) {
    AssembleTokensPush p{uint32_t(c.rows), uint32_t(T), uint32_t(n_special), uint32_t(C), uint32_t(special.shape[0]),
                         uint32_t(src.frame_stride), uint32_t(c[1].first), pos ? 1u : 0u, uint32_t(c[2].first),
                         uint32_t(c[3].first), uint32_t(c.first_row)};
    const int64_t n = c.rows * T * C;
    rec.dispatch(k, {c[0].span, c[1].span, c[2].span, c[3].span}, p, {grid_groups(ctx, n, kLocal)},
                 {"assemble_tokens", shape_string(out.shape), 0, 12.0 * n});
  }
}

}  // namespace vge::ops
