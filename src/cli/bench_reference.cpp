#include "cli/bench_reference.h"

#include <dlfcn.h>
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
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

// OpenBLAS, opened on first use. The CBLAS ABI is fixed (the enum values below are the
// standard's), so no header is needed; openblas_get_corename / _num_threads are optional.
struct OpenBlas {
  using Sgemm = void (*)(int order, int trans_a, int trans_b, int m, int n, int k, float alpha, const float* a, int lda,
                         const float* b, int ldb, float beta, float* c, int ldc);
  Sgemm sgemm = nullptr;
  int (*get_num_threads)() = nullptr;
  void (*set_num_threads)(int) = nullptr;
  char* (*get_corename)() = nullptr;
  std::string library, missing;
};
constexpr int kCblasRowMajor = 101, kCblasNoTrans = 111, kCblasTrans = 112;

OpenBlas open_blas() {
  OpenBlas b;
  const char* forced = std::getenv("VGGT_EDGE_OPENBLAS");
  const std::vector<std::string> names =
      forced && *forced ? std::vector<std::string>{forced} : std::vector<std::string>{"libopenblas.so.0", "libopenblas.so"};
  std::string tried;
  for (const auto& name : names) {
    void* h = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      tried += (tried.empty() ? "" : ", ") + name;
      continue;
    }
    b.sgemm = reinterpret_cast<OpenBlas::Sgemm>(dlsym(h, "cblas_sgemm"));
    if (!b.sgemm) {
      tried += (tried.empty() ? "" : ", ") + name + " (no cblas_sgemm)";
      dlclose(h);
      continue;
    }
    b.get_num_threads = reinterpret_cast<int (*)()>(dlsym(h, "openblas_get_num_threads"));
    b.set_num_threads = reinterpret_cast<void (*)(int)>(dlsym(h, "openblas_set_num_threads"));
    b.get_corename = reinterpret_cast<char* (*)()>(dlsym(h, "openblas_get_corename"));
    b.library = name;
    return b;  // kept open for the process
  }
  b.missing = "OpenBLAS not found (tried " + tried +
              (forced && *forced ? ", from VGGT_EDGE_OPENBLAS" : "") + "; Debian: apt-get install libopenblas0)";
  return b;
}

const OpenBlas& blas() {
  static const OpenBlas b = open_blas();
  return b;
}

// Pins OpenBLAS to one thread for a scope (the loops around it own the cores).
struct SingleThreadedBlas {
  int saved = 0;
  SingleThreadedBlas() {
    if (blas().get_num_threads && blas().set_num_threads) saved = blas().get_num_threads(), blas().set_num_threads(1);
  }
  ~SingleThreadedBlas() {
    if (saved) blas().set_num_threads(saved);
  }
};

}  // namespace

void reference_sgemm(bool transpose_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a, const float* b,
                     float* c) {
  if (blas().sgemm) {
    blas().sgemm(kCblasRowMajor, kCblasNoTrans, transpose_b ? kCblasTrans : kCblasNoTrans, int(m), int(n), int(k),
                 alpha, a, int(k), b, transpose_b ? int(k) : int(n), 0.0f, c, int(n));
    return;
  }
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<const RowMajor> A(a, m, k);
  Eigen::Map<RowMajor> C(c, m, n);
  if (transpose_b)
    C.noalias() = alpha * (A * Eigen::Map<const RowMajor>(b, n, k).transpose());
  else
    C.noalias() = alpha * (A * Eigen::Map<const RowMajor>(b, k, n));
}

CpuReferenceInfo cpu_reference_info() {
  CpuReferenceInfo info;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  info.isa = __builtin_cpu_supports("avx512f") ? "avx512f" : __builtin_cpu_supports("avx2") ? "avx2" : "baseline x86-64";
#else
  info.isa = "baseline";
#endif
  info.threads = omp_get_max_threads();
  const OpenBlas& b = blas();
  if (!b.sgemm) {
    info.missing = b.missing;
    return info;
  }
  const char* core = b.get_corename ? b.get_corename() : nullptr;
  info.blas = "OpenBLAS " + std::string(core ? core : b.library.c_str()) +
              (b.get_num_threads ? ", " + std::to_string(b.get_num_threads()) + " threads" : std::string());
  return info;
}

std::string CpuReferenceInfo::text() const {
  if (!timed()) return "not timed: " + missing;
  return blas + "; loops " + isa + ", " + std::to_string(threads) + " OpenMP threads";
}

void reference_attention(const float* qkv, int64_t B, int64_t N, int64_t heads, int64_t dim, float* out) {
  const int64_t C = heads * dim;
  const float scale = 1.0f / std::sqrt(float(dim));
  // Heads in parallel, one single-threaded sgemm each (as PyTorch's CPU bmm splits batches): no
  // OpenMP and OpenBLAS threads competing for the same cores between the steps.
  const SingleThreadedBlas single;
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
      reference_sgemm(true, N, N, dim, scale, Q.data(), K.data(), S.data());
      for (int64_t n = 0; n < N; ++n) softmax_row(S.data() + n * N, N);
      reference_sgemm(false, N, dim, N, 1.0f, S.data(), V.data(), O.data());
      for (int64_t n = 0; n < N; ++n) std::copy_n(O.data() + n * dim, dim, out + (b * N + n) * C + h * dim);
    }
  }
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
  {
    const SingleThreadedBlas single;
#pragma omp parallel
    {
      const int64_t T = omp_get_num_threads(), t = omp_get_thread_num();
      const int64_t r0 = rows * t / T, r1 = rows * (t + 1) / T;
      if (r1 > r0) reference_sgemm(true, r1 - r0, OC, K, 1.0f, col.data() + r0 * K, w, out + r0 * OC);
    }
  }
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
