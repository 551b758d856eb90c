#include "cli/bench_reference.h"

#include <cblas.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vge::cli {

namespace {

#if defined(__x86_64__) && defined(__GNUC__)
#define VGE_HOST_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define VGE_HOST_CLONES
#endif

// One row of scores -> probabilities, in place.
VGE_HOST_CLONES void softmax_row(float* s, int64_t n) {
  float m = -std::numeric_limits<float>::infinity();
#pragma omp simd reduction(max : m)
  for (int64_t i = 0; i < n; ++i) m = std::max(m, s[i]);
  float sum = 0;
#pragma omp simd reduction(+ : sum)
  for (int64_t i = 0; i < n; ++i) {
    s[i] = std::exp(s[i] - m);
    sum += s[i];
  }
  const float inv = 1.0f / sum;
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) s[i] *= inv;
}

VGE_HOST_CLONES float squared_distance_f32(const float* a, const float* b, int64_t dim) {
  float s = 0;
#pragma omp simd reduction(+ : s)
  for (int64_t i = 0; i < dim; ++i) {
    const float d = a[i] - b[i];
    s += d * d;
  }
  return s;
}

VGE_HOST_CLONES void add_bias_rows(float* y, const float* b, int64_t rows, int64_t n) {
#pragma omp parallel for
  for (int64_t r = 0; r < rows; ++r) {
    float* row = y + r * n;
#pragma omp simd
    for (int64_t i = 0; i < n; ++i) row[i] += b[i];
  }
}

}  // namespace

CpuReferenceInfo cpu_reference_info() {
  CpuReferenceInfo info;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  info.isa = __builtin_cpu_supports("avx512f") ? "avx512f" : __builtin_cpu_supports("avx2") ? "avx2" : "baseline x86-64";
#else
  info.isa = "baseline";
#endif
  info.threads = omp_get_max_threads();
  const char* core = openblas_get_corename();
  info.blas = std::string("OpenBLAS ") + (core ? core : "?") + ", " + std::to_string(openblas_get_num_threads()) + " threads";
  return info;
}

std::string CpuReferenceInfo::text() const {
  return blas + "; loops " + isa + ", " + std::to_string(threads) + " OpenMP threads";
}

void reference_attention(const float* qkv, int64_t B, int64_t N, int64_t heads, int64_t dim, float* out) {
  const int64_t C = heads * dim;
  const float scale = 1.0f / std::sqrt(float(dim));
  // Heads in parallel, one single-threaded sgemm each (as PyTorch's CPU bmm splits batches): no
  // OpenMP and OpenBLAS threads competing for the same cores between the steps.
  const int blas_threads = openblas_get_num_threads();
  openblas_set_num_threads(1);
#pragma omp parallel
  {
    std::vector<float> Q(size_t(N * dim)), K(Q.size()), V(Q.size()), S(size_t(N * N)), O(Q.size());
#pragma omp for schedule(dynamic)
    for (int64_t bh = 0; bh < B * heads; ++bh) {
      const int64_t b = bh / heads, h = bh % heads;
      for (int64_t n = 0; n < N; ++n) {
        const float* row = qkv + (b * N + n) * 3 * C + h * dim;
        std::copy(row, row + dim, Q.data() + n * dim);
        std::copy(row + C, row + C + dim, K.data() + n * dim);
        std::copy(row + 2 * C, row + 2 * C + dim, V.data() + n * dim);
      }
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, int(N), int(N), int(dim), scale, Q.data(), int(dim),
                  K.data(), int(dim), 0.0f, S.data(), int(N));
      for (int64_t n = 0; n < N; ++n) softmax_row(S.data() + n * N, N);
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, int(N), int(dim), int(N), 1.0f, S.data(), int(N),
                  V.data(), int(dim), 0.0f, O.data(), int(dim));
      for (int64_t n = 0; n < N; ++n) std::copy_n(O.data() + n * dim, dim, out + (b * N + n) * C + h * dim);
    }
  }
  openblas_set_num_threads(blas_threads);
}

void reference_conv_nhwc(const float* x, int64_t F, int64_t H, int64_t W, int64_t C, const float* w, const float* b,
                         int64_t OC, int64_t k, int64_t stride, int64_t pad, float* out) {
  const int64_t OH = (H + 2 * pad - k) / stride + 1, OW = (W + 2 * pad - k) / stride + 1;
  const int64_t rows = F * OH * OW, K = k * k * C;
  // Kept across calls: a fresh 100+ MB buffer per call would time page faults, not the conv.
  static std::vector<float> col;
  col.resize(size_t(rows * K));
#pragma omp parallel for
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t f = r / (OH * OW), oy = r / OW % OH, ox = r % OW;
    float* dst = col.data() + r * K;
    for (int64_t ky = 0; ky < k; ++ky)
      for (int64_t kx = 0; kx < k; ++kx, dst += C) {
        const int64_t iy = oy * stride - pad + ky, ix = ox * stride - pad + kx;
        if (iy < 0 || ix < 0 || iy >= H || ix >= W)
          std::fill(dst, dst + C, 0.f);
        else
          std::copy_n(x + ((f * H + iy) * W + ix) * C, C, dst);
      }
  }
  // One block of rows per thread, single-threaded sgemm each (OpenMP's spinning threads would
  // otherwise compete with OpenBLAS's own for the cores right after the im2col).
  const int blas_threads = openblas_get_num_threads();
  openblas_set_num_threads(1);
#pragma omp parallel
  {
    const int64_t T = omp_get_num_threads(), t = omp_get_thread_num();
    const int64_t r0 = rows * t / T, r1 = rows * (t + 1) / T;
    if (r1 > r0)
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, int(r1 - r0), int(OC), int(K), 1.0f, col.data() + r0 * K,
                  int(K), w, int(K), 0.0f, out + r0 * OC, int(OC));
  }
  openblas_set_num_threads(blas_threads);
  add_bias_rows(out, b, rows, OC);
}

FarthestFirstResult reference_farthest_first(const float* x, int64_t n, int64_t dim, int64_t first, int64_t k) {
  FarthestFirstResult r;
  std::vector<float> d(size_t(n), std::numeric_limits<float>::infinity());
  int64_t c = first;
  for (int64_t step = 0; step < k; ++step) {
    r.order.push_back(c);
    const float* xc = x + c * dim;
    int64_t best = 0;
    float best_d = -1;
#pragma omp parallel
    {
      int64_t tb = 0;
      float td = -1;
#pragma omp for nowait
      for (int64_t i = 0; i < n; ++i) {
        d[size_t(i)] = std::min(d[size_t(i)], squared_distance_f32(x + i * dim, xc, dim));
        if (d[size_t(i)] > td) td = d[size_t(i)], tb = i;
      }
#pragma omp critical
      if (td > best_d || (td == best_d && tb < best)) best_d = td, best = tb;
    }
    c = best;
    r.radius = std::sqrt(double(best_d));
  }
  return r;
}

}  // namespace vge::cli
