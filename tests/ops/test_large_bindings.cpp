// Every op whose bindings grow with the frame count, at sizes past one binding (lavapipe: 128 MiB),
// against its CPU reference: the split of ops/row_chunks.h, with chunk starts that are not on
// an aligned offset (odd first elements and strides) so the aligned-below binding plus the
// shader's `first` offset is what is tested. Shapes are VGGT-1B's where it has them (C = 1024,
// 16 heads of 64, 1374 tokens per 518² frame). Skipped on devices whose bindings reach 1 GiB
// (the sizes would then be several GiB).
#include <gtest/gtest.h>

#include <cmath>

#include "ops/adaln_modulate.h"
#include "ops/assemble_tokens.h"
#include "ops/attention.h"
#include "ops/copy_rows.h"
#include "ops/elementwise.h"
#include "ops/layer_norm.h"
#include "ops/patch_im2col.h"
#include "ops/qk_norm_rope.h"
#include "ops/ref/reference.h"
#include "ops/row_chunks.h"
#include "ops/softmax.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

// Floats in one storage binding, or 0 (skip) where that is over 1 GiB.
int64_t binding_floats(Context& ctx) {
  const uint64_t range = ctx.caps().max_storage_buffer_range;
  return range >= (1ull << 30) ? 0 : int64_t(range / 4);
}
#define SKIP_ON_HUGE_BINDINGS(ctx)                                                                 \
  if (binding_floats(ctx) == 0)                                                                    \
  GTEST_SKIP() << "device allows bindings of " << ctx.caps().max_storage_buffer_range << " bytes"

TEST(RowChunks, ChunksCoverEveryRowOnceWithinTheLimit) {
  Context& ctx = context();
  const int64_t limit = ops::binding_limit_elements(ctx, DType::F32, VK_FORMAT_UNDEFINED);
  // A [rows, 3 * 1024] tensor just past two bindings, read from an odd first element.
  const int64_t cols = 3072, rows = 2 * limit / cols + 5;
  // Only the chunk arithmetic runs: the span is not a real buffer.
  TensorView big{BufferSpan{VK_NULL_HANDLE, 256, uint64_t(rows * cols + 7) * 4, nullptr}, {rows * cols + 7}, DType::F32};
  const auto chunks = ops::row_chunks(ctx, "test", rows, {ops::RowOperand{"big", big, 7, cols, cols}}, 16);
  ASSERT_GE(chunks.size(), 3u);
  int64_t next = 0;
  for (const auto& c : chunks) {
    EXPECT_EQ(c.first_row, next);
    if (&c != &chunks.back()) {
      EXPECT_EQ(c.rows % 16, 0);
    }
    next += c.rows;
    const auto& b = c[0];
    EXPECT_LE(b.span.size, ctx.caps().max_storage_buffer_range);
    EXPECT_EQ(b.span.offset % ctx.caps().min_storage_buffer_offset_alignment, 0u);
    // The chunk's first element sits `first` floats into its binding, and its last is inside it.
    EXPECT_EQ(b.span.offset + uint64_t(b.first) * 4, 256 + uint64_t(7 + c.first_row * cols) * 4);
    EXPECT_LE(uint64_t(b.first + (c.rows - 1) * cols + cols) * 4, b.span.size);
  }
  EXPECT_EQ(next, rows);
}

TEST(RowChunks, ErrorNamesTheOpTheTensorAndTheSize) {
  Context& ctx = context();
  const int64_t limit = ops::binding_limit_elements(ctx, DType::F32, VK_FORMAT_UNDEFINED);
  TensorView big{BufferSpan{VK_NULL_HANDLE, 0, uint64_t(limit + 64) * 4, nullptr}, {1, limit + 64}, DType::F32};
  try {
    ops::row_chunks(ctx, "my_op", 1, {ops::rows_of("weights", big)});
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("my_op"), std::string::npos) << what;
    EXPECT_NE(what.find("weights"), std::string::npos) << what;
    EXPECT_NE(what.find("exceeds one binding"), std::string::npos) << what;
  }
}

TEST(LargeBindings, QkNormRopeOnEightFramesOf518Squared) {
  // The global-attention QKV of 8 frames at 518²: 10992 tokens × 3072 floats = 129 MiB, the
  // binding that stopped `reconstruct --frames 8` on square input.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t heads = 16, d = 64, C = heads * d, special = 5, g = 37, P = special + g * g;
  const int64_t frames = std::max<int64_t>(8, binding_floats(ctx) / (P * 3 * C) + 1), tokens = frames * P;
  const uint32_t seed = test_seed();
  auto qkv = random_floats(size_t(tokens * 3 * C), seed, -2.f, 2.f);
  auto qn = random_floats(2 * d, seed + 1), kn = random_floats(2 * d, seed + 2);
  const int64_t max_pos = g + 1;
  auto table = ops::rope_table(d, max_pos, 100.f);
  Tensor t = Tensor::from_host(ctx, {tokens, 3 * C}, qkv.data(), "qkv");
  Tensor q = Tensor::from_host(ctx, {2 * d}, qn.data(), "qn"), k = Tensor::from_host(ctx, {2 * d}, kn.data(), "kn");
  Tensor r = Tensor::from_host(ctx, {int64_t(table.size())}, table.data(), "rope");
  Recorder rec(ctx);
  const TensorView qv = q, kv = k, rv = r;
  ops::qk_norm_rope(rec, t, heads, &qv, &kv, 1e-5f, &rv, max_pos, {P, special, g});
  rec.run();
  ref::qk_norm_rope(qkv, tokens, heads, d, qn, kn, 1e-5f, true, 100.f, P, special, g);
  expect_close(t.to_host(ctx), qkv, 3e-6, 1e-12, "qk_norm_rope " + std::to_string(frames) + " frames");
}

TEST(LargeBindings, CopyRowsIntoTheConcatenatedLayerOutput) {
  // tokens [S·P, C] into out [S·P, 2C] at column C (the aggregator's cat(frame, global)), with
  // odd first elements on both sides so no chunk starts aligned.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t C = 1024, rows = binding_floats(ctx) / (2 * C) + 301;
  const uint32_t seed = test_seed();
  auto src = random_floats(size_t(rows * C + 3), seed);
  Tensor s = Tensor::from_host(ctx, {rows * C + 3}, src.data(), "src");
  std::vector<float> init(size_t(rows * 2 * C + 5), -7.f);
  Tensor dst = Tensor::from_host(ctx, {rows * 2 * C + 5}, init.data(), "dst");
  Recorder rec(ctx);
  ops::copy_rows(rec, s, 3, C, dst, C + 5, 2 * C, rows, C);
  rec.run();
  auto want = init;
  for (int64_t r = 0; r < rows; ++r)
    std::copy_n(src.begin() + 3 + r * C, C, want.begin() + C + 5 + r * 2 * C);
  expect_close(dst.to_host(ctx), want, 0, 0, "copy_rows");
}

TEST(LargeBindings, AssembleTokensWithSpecialSetsPerFrame) {
  // Frame 0 takes special set 0 and every other frame set 1, also frames that start a later chunk.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t C = 1024, n_special = 5, patches = 1369, T = n_special + patches;
  const int64_t F = binding_floats(ctx) / (T * C) + 3, src_stride = (patches + 1) * C, src_first = C;
  const uint32_t seed = test_seed();
  auto special = random_floats(size_t(2 * n_special * C), seed);
  auto src = random_floats(size_t(F * src_stride), seed + 1);
  auto pos = random_floats(size_t((patches + 2) * C), seed + 2);
  Tensor sp = Tensor::from_host(ctx, {2, n_special, C}, special.data(), "special");
  Tensor s = Tensor::from_host(ctx, {F * src_stride}, src.data(), "src");
  Tensor p = Tensor::from_host(ctx, {patches + 2, C}, pos.data(), "pos");
  Tensor out(ctx, {F, T, C}, DType::F32, "out");
  Recorder rec(ctx);
  const TensorView pv = p;
  ops::assemble_tokens(rec, sp, {s, src_stride, src_first}, &pv, 1, out);
  rec.run();
  std::vector<float> want(size_t(F * T * C));
  for (int64_t f = 0; f < F; ++f)
    for (int64_t t = 0; t < T; ++t)
      for (int64_t c = 0; c < C; ++c) {
        const size_t o = size_t((f * T + t) * C + c);
        if (t < n_special)
          want[o] = special[size_t(((f == 0 ? 0 : 1) * n_special + t) * C + c)];
        else
          want[o] = src[size_t(f * src_stride + src_first + (t - n_special) * C + c)] +
                    pos[size_t((1 + t - n_special) * C + c)];
      }
  expect_close(out.to_host(ctx), want, 0, 0, "assemble_tokens " + std::to_string(F) + " frames");
}

TEST(LargeBindings, PatchIm2colOfManyFrames) {
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t ps = 14, H = 518, W = 392, gh = H / ps, gw = W / ps, K = 3 * ps * ps;
  const int64_t F = binding_floats(ctx) / (3 * H * W) + 2;
  const uint32_t seed = test_seed();
  auto img = random_floats(size_t(F * 3 * H * W), seed, 0.f, 1.f);
  Tensor images = Tensor::from_host(ctx, {F, 3, H, W}, img.data(), "images");
  Tensor col(ctx, {F * gh * gw, K}, DType::F32, "col");
  const std::array<float, 3> mean{0.485f, 0.456f, 0.406f}, sd{0.229f, 0.224f, 0.225f};
  Recorder rec(ctx);
  ops::patch_im2col(rec, images, ps, mean, sd, col);
  rec.run();
  const auto want = ref::patch_im2col(img, F, H, W, ps, mean.data(), sd.data());
  expect_close(col.to_host(ctx), want, 1e-6, 1e-12, "patch_im2col " + std::to_string(F) + " frames");
}

TEST(LargeBindings, AdalnModulateRowsPastOneBinding) {
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t C = 1024, rows = binding_floats(ctx) / (3 * C) + 77;
  const uint32_t seed = test_seed();
  auto x = random_floats(size_t(rows * C), seed), mod = random_floats(size_t(rows * 3 * C), seed + 1);
  Tensor xt = Tensor::from_host(ctx, {rows, C}, x.data(), "x"), mt = Tensor::from_host(ctx, {rows, 3 * C}, mod.data(), "mod");
  Tensor y(ctx, {rows, C}, DType::F32, "y");
  Recorder rec(ctx);
  ops::adaln_modulate(rec, xt, mt, 1e-6f, y);
  rec.run();
  std::vector<float> want(x.size());
  ref::adaln_modulate(x, mod, rows, C, 1e-6f, want);
  expect_close(y.to_host(ctx), want, 2e-5, 1e-11, "adaln_modulate");
}

TEST(LargeBindings, LayerNormAndSoftmaxOfAnOddRowView) {
  // A view that starts one row into its tensor: no chunk of it is aligned by construction.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t C = 1027, rows = binding_floats(ctx) / C + 33;
  const uint32_t seed = test_seed();
  auto x = random_floats(size_t((rows + 1) * C), seed, -3.f, 3.f);
  auto w = random_floats(size_t(C), seed + 1), b = random_floats(size_t(C), seed + 2);
  Tensor xt = Tensor::from_host(ctx, {rows + 1, C}, x.data(), "x");
  Tensor wt = Tensor::from_host(ctx, {C}, w.data(), "w"), bt = Tensor::from_host(ctx, {C}, b.data(), "b");
  Tensor y(ctx, {rows + 1, C}, DType::F32, "y");
  const TensorView xv = xt.view().rows(1, rows), yv = y.view().rows(1, rows), wv = wt, bv = bt;
  const std::vector<float> xs(x.begin() + C, x.end());
  std::vector<float> want(xs.size());
  Recorder rec(ctx);
  ops::layer_norm(rec, xv, &wv, &bv, 1e-6f, yv);
  rec.run();
  auto got = y.to_host(ctx);
  ref::layer_norm(xs, w, b, rows, C, 1e-6f, want);
  expect_close(std::vector<float>(got.begin() + C, got.end()), want, 5e-5, 1e-11, "layer_norm");
  ops::softmax(rec, xv, 0.7f, yv);
  rec.run();
  got = y.to_host(ctx);
  ref::softmax(xs, rows, C, 0.7f, want);
  expect_close(std::vector<float>(got.begin() + C, got.end()), want, 1e-7, 1e-11, "softmax");
}

TEST(LargeBindings, BroadcastAddWhosePeriodIsNotAligned) {
  // b of 1000 floats: chunks are multiples of 1000 elements, so their starts are not 256-byte
  // aligned and the binding starts below them.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t len = 1000, rows = binding_floats(ctx) / len + 11, n = rows * len;
  const uint32_t seed = test_seed();
  auto a = random_floats(size_t(n), seed), b = random_floats(size_t(len), seed + 1);
  Tensor at = Tensor::from_host(ctx, {rows, len}, a.data(), "a"), bt = Tensor::from_host(ctx, {len}, b.data(), "b");
  Tensor y(ctx, {rows, len}, DType::F32, "y");
  Recorder rec(ctx);
  ops::mul(rec, at, bt, y);
  rec.run();
  std::vector<float> want(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) want[size_t(i)] = a[size_t(i)] * b[size_t(i % len)];
  expect_close(y.to_host(ctx), want, 0, 0, "mul");
}

}  // namespace
}  // namespace vge::test

namespace vge::test {
namespace {

TEST(LargeBindings, CopyRowsToFp16AndBack) {
  // The aggregator's kept layer outputs in fp16: tokens [rows, C] fp32 → out [rows, 2C] fp16 at
  // column C (past one binding in fp16 bytes), then back to fp32 rows as the DPT head reads them.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  if (!ctx.caps().storage_16bit) GTEST_SKIP() << "device without 16-bit storage";
  const int64_t C = 1024, rows = binding_floats(ctx) * 2 / (2 * C) + 17;
  const uint32_t seed = test_seed();
  auto src = random_floats(size_t(rows * C), seed, -70000.f, 70000.f);  // some beyond fp16's range: inf
  src[5] = 1e-6f;                                                        // a subnormal in fp16
  Tensor s = Tensor::from_host(ctx, {rows, C}, src.data(), "src");
  Tensor half(ctx, {rows, 2 * C}, DType::F16, "half"), back(ctx, {rows, C}, DType::F32, "back");
  Recorder rec(ctx);
  ops::copy_rows(rec, s, 0, C, half, C, 2 * C, rows, C);
  ops::copy_rows(rec, half, C, 2 * C, back, 0, C, rows, C);
  rec.run();
  std::vector<float> want(src.size());
  for (size_t i = 0; i < src.size(); ++i) want[i] = f16_to_f32(f32_to_f16(src[i]));
  const auto got = back.to_host(ctx);
  size_t mismatches = 0;
  for (size_t i = 0; i < got.size(); ++i)
    if (!(got[i] == want[i] || (std::isinf(got[i]) && got[i] == want[i]))) ++mismatches;
  EXPECT_EQ(mismatches, 0u) << "of " << got.size() << " values (first: " << got[0] << " vs " << want[0] << ")";
  Recorder rec2(ctx);
  EXPECT_THROW(ops::copy_rows(rec2, half, 0, C, half, C, 2 * C, 1, C), Error);  // F16 -> F16 is not a variant
}

}  // namespace
}  // namespace vge::test

namespace vge::test {
namespace {

// softmax(q·kᵀ·scale)·v of one query row against `nk` keys, per head, in double.
std::vector<float> attention_row(const float* q, const std::vector<float>& kv, int64_t nk, int64_t kstride, int64_t koff,
                                 int64_t voff, int64_t heads, int64_t d, double scale) {
  std::vector<float> o(size_t(heads * d));
  for (int64_t h = 0; h < heads; ++h) {
    std::vector<double> s(static_cast<size_t>(nk));
    double m = -1e300, sum = 0;
    for (int64_t j = 0; j < nk; ++j) {
      double dot = 0;
      for (int64_t i = 0; i < d; ++i) dot += double(q[h * d + i]) * kv[size_t(j * kstride + koff + h * d + i)];
      m = std::max(m, s[size_t(j)] = dot * scale);
    }
    for (auto& v : s) sum += (v = std::exp(v - m));
    for (int64_t i = 0; i < d; ++i) {
      double acc = 0;
      for (int64_t j = 0; j < nk; ++j) acc += s[size_t(j)] * kv[size_t(j * kstride + voff + h * d + i)];
      o[size_t(h * d + i)] = float(acc / sum);
    }
  }
  return o;
}

TEST(LargeBindings, AttentionOutputSplitByQueryRowsAndByBatches) {
  // Few keys keep it cheap; the output rows are far apart (a wide destination), so the output
  // range passes one binding: split by query rows (one batch), then by batches.
  Context& ctx = context();
  SKIP_ON_HUGE_BINDINGS(ctx);
  const int64_t heads = 2, d = 8, C = heads * d, nk = 37;
  const uint32_t seed = test_seed();
  {
    const int64_t ostride = 4100, nq = binding_floats(ctx) / ostride + 97;
    auto qkv = random_floats(size_t(nq * 3 * C), seed, -2.f, 2.f);
    Tensor t = Tensor::from_host(ctx, {nq, 3 * C}, qkv.data(), "qkv");
    std::vector<float> init(size_t(nq * ostride), -5.f);
    Tensor o = Tensor::from_host(ctx, {nq * ostride}, init.data(), "o");
    Recorder rec(ctx);
    ops::attention(rec, {1, nq, nk, heads, d}, {t, 0, 3 * C, 0}, {t, C, 3 * C, 0}, {t, 2 * C, 3 * C, 0}, {o, 3, ostride, 0},
                   0.35f);
    rec.run();
    const auto got = o.to_host(ctx);
    for (int64_t r : {int64_t(0), int64_t(1), nq / 2, binding_floats(ctx) / ostride, nq - 1}) {
      const auto want = attention_row(&qkv[size_t(r * 3 * C)], qkv, nk, 3 * C, C, 2 * C, heads, d, 0.35);
      expect_close(std::vector<float>(got.begin() + r * ostride + 3, got.begin() + r * ostride + 3 + C), want, 2e-6,
                   1e-11, "query row " + std::to_string(r));
    }
    EXPECT_EQ(got[5 + C], -5.f) << "columns past the heads are untouched";
  }
  {
    const int64_t B = 3, n = 40, bstride = binding_floats(ctx) / 2 + 13;
    auto qkv = random_floats(size_t(B * n * 3 * C), seed + 1, -2.f, 2.f);
    Tensor t = Tensor::from_host(ctx, {B * n, 3 * C}, qkv.data(), "qkv");
    Tensor o(ctx, {B * bstride}, DType::F32, "o");
    Recorder rec(ctx);
    ops::attention(rec, {B, n, n, heads, d}, {t, 0, 3 * C, n * 3 * C}, {t, C, 3 * C, n * 3 * C},
                   {t, 2 * C, 3 * C, n * 3 * C}, {o, 0, C, bstride}, 0.35f);
    rec.run();
    const auto got = o.to_host(ctx);
    for (int64_t b = 0; b < B; ++b) {
      const std::vector<float> kv(qkv.begin() + b * n * 3 * C, qkv.begin() + (b + 1) * n * 3 * C);
      for (int64_t r : {int64_t(0), n - 1}) {
        const auto want = attention_row(&kv[size_t(r * 3 * C)], kv, n, 3 * C, C, 2 * C, heads, d, 0.35);
        expect_close(std::vector<float>(got.begin() + b * bstride + r * C, got.begin() + b * bstride + (r + 1) * C), want,
                     2e-6, 1e-11, "batch " + std::to_string(b) + " row " + std::to_string(r));
      }
    }
  }
}

}  // namespace
}  // namespace vge::test
