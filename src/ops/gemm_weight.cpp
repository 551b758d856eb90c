#include "ops/gemm_weight.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <thread>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif
#include <vector>

#include "ops/common.h"
#include "ops/gemm.h"

namespace vge::ops {

const char* weight_format_name(WeightFormat f) {
  switch (f) {
    case WeightFormat::F32: return "f32";
    case WeightFormat::F16: return "f16";
    case WeightFormat::I8: return "int8";
    case WeightFormat::I4: return "int4";
    case WeightFormat::I8G: return "int8g";
  }
  return "?";
}

bool parse_weight_format(std::string_view s, WeightFormat& out) {
  for (WeightFormat f : {WeightFormat::F32, WeightFormat::F16, WeightFormat::I8, WeightFormat::I4, WeightFormat::I8G})
    if (s == weight_format_name(f)) {
      out = f;
      return true;
    }
  return false;
}

int64_t weight_values_per_word(WeightFormat f) {
  switch (f) {
    case WeightFormat::F32: return 1;
    case WeightFormat::F16: return 2;
    case WeightFormat::I8:
    case WeightFormat::I8G: return 4;
    case WeightFormat::I4: return 8;
  }
  return 1;
}

int64_t weight_row_words(WeightFormat f, int64_t K) {
  if (f == WeightFormat::F32) return K;
  const int64_t per_texel = 4 * weight_values_per_word(f);
  return (K + per_texel - 1) / per_texel * 4;
}

GemmWeight::GemmWeight(const TensorView& w) {
  require_f32(w, "linear", "weight");
  require(w.shape.size() == 2, "linear", "weight must be [N, K], got " + shape_string(w.shape));
  N = w.shape[0];
  K = w.shape[1];
  row_words = K;
  data = w.span;
}

namespace {

// Writes N rows of `row_bytes` into `dst` in the device's order, every word of it (padding as
// zeros: device memory may hold an earlier weight's bytes), in one sequential pass over `dst`,
// each destination row `dst_row_words` words:
//   lanes 0: plain rows;
//   lanes S: the rotate kernel's order, rows in blocks of S (N padded with zero rows), texel[((n/S)·ptexels + b·S + st)·S + n%S] = texel
//            b·S + (st + n%S) mod S of row n (shaders/gemm_rotate.comp).
// One pass straight from the file's mapping into mapped device memory is what keeps streaming
// fp32 weights affordable: the copies and zero-fills of host staging vectors were half of it.
void write_device_order(std::byte* dst, const std::byte* src, int64_t N, size_t row_bytes, int64_t dst_row_words,
                        uint32_t S) {
  if (S == 0) {
    const size_t dst_row = size_t(dst_row_words) * 4;
    for (int64_t n = 0; n < N; ++n) {
      std::memcpy(dst + size_t(n) * dst_row, src + size_t(n) * row_bytes, row_bytes);
      std::memset(dst + size_t(n) * dst_row + row_bytes, 0, dst_row - row_bytes);
    }
    return;
  }
  const int64_t ptexels = dst_row_words / 4, nblocks = (N + S - 1) / S;
  const auto blocks = [&](int64_t nb0, int64_t nb1) {
    std::byte* out = dst + size_t(nb0 * ptexels * S) * 16;
    for (int64_t nb = nb0; nb < nb1; ++nb)
      for (int64_t b = 0; b < ptexels / S; ++b)
        for (int64_t st = 0; st < S; ++st)
          for (int64_t l = 0; l < S; ++l, out += 16) {
            const int64_t n = nb * S + l;
            const int64_t chunk = st + l < S ? st + l : st + l - S;  // the chunk lane l reads at step st
            const size_t at = size_t(b * S + chunk) * 16;
            if (n < N && at + 16 <= row_bytes) {
              std::memcpy(out, src + size_t(n) * row_bytes + at, 16);  // a fixed size: inlined
              continue;
            }
            const size_t have = n < N && at < row_bytes ? row_bytes - at : 0;
            if (have) std::memcpy(out, src + size_t(n) * row_bytes + at, have);
            std::memset(out + have, 0, 16 - have);
          }
  };
  // Large weights on two threads: a streamed model packs GBs per forward while the device waits.
  const uint64_t bytes = uint64_t(nblocks) * S * ptexels * 16;
  if (bytes < (8u << 20) || nblocks < 2) return blocks(0, nblocks);
  std::thread half(blocks, nblocks / 2, nblocks);
  blocks(0, nblocks / 2);
  half.join();
}

// Freshly allocated mapped memory (a streamed weight's, each forward) faults in page by page as it
// is first written, which under a hypervisor cost as much as the copy; one madvise maps it at
// once (MADV_POPULATE_WRITE, Linux 5.14; contents unchanged; elsewhere nothing is done).
void prefault_for_writing(std::byte* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
  const uintptr_t first = (uintptr_t(p) + page - 1) / page * page, last = (uintptr_t(p) + bytes) / page * page;
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);  // advice
#else
  (void)p, (void)bytes;
#endif
}

int64_t rotated_row_words(int64_t row_words, uint32_t S) {
  const int64_t texels = row_words / 4;
  return (texels + S - 1) / S * S * 4;
}

}  // namespace

std::vector<uint32_t> pack_rotated(const uint32_t* rows, int64_t N, int64_t row_words, uint32_t S,
                                   int64_t* packed_row_words) {
  require(row_words % 4 == 0 && S > 0, "pack_rotated", "rows must be whole 16-byte texels");
  *packed_row_words = rotated_row_words(row_words, S);
  const int64_t nblocks = (N + S - 1) / S;
  std::vector<uint32_t> out(size_t(nblocks * S * *packed_row_words));
  write_device_order(reinterpret_cast<std::byte*>(out.data()), reinterpret_cast<const std::byte*>(rows), N,
                     size_t(row_words) * 4, *packed_row_words, S);
  return out;
}

namespace {

GemmWeight base_weight(WeightFormat f, int64_t N, int64_t K) {
  require(N > 0 && K > 0, "upload_weight", "empty weight [" + std::to_string(N) + ", " + std::to_string(K) + "]");
  GemmWeight w;
  w.format = f;
  w.N = N;
  w.K = K;
  w.row_words = weight_row_words(f, K);
  return w;
}

// Uploads N rows of `row_bytes` (unpadded) in the device's order: packed for the rotate kernel,
// plain otherwise, padded to `w.row_words`. Written straight into the tensor where the device
// memory is mapped (UMA: lavapipe, integrated GPUs), through one host buffer elsewhere.
// Fills w.data / w.row_words / w.packed_lanes; returns the tensor holding the data.
Tensor upload_rows(Context& ctx, GemmWeight& w, const void* src, size_t row_bytes, DType dtype, const std::string& name) {
  const GemmPlan plan = gemm_plan(ctx, w.format, w.K, false);
  int64_t row_words = w.row_words, n_rows = w.N;
  uint32_t lanes = 0;
  if (plan.kernel == GemmKernel::Rotate && w.row_words % 4 == 0) {
    lanes = plan.lanes;
    row_words = rotated_row_words(w.row_words, lanes);
    n_rows = (w.N + lanes - 1) / lanes * lanes;
    w.packed_lanes = lanes;
  }
  const int64_t elems = row_words * 4 / int64_t(dtype_size(dtype));
  Tensor t(ctx, {n_rows, elems}, dtype, name);
  const auto* from = static_cast<const std::byte*>(src);
  if (std::byte* host = t.view().span.host) {
    prefault_for_writing(host, t.bytes());
    write_device_order(host, from, w.N, row_bytes, row_words, lanes);
  } else {
    // Not zero-filled first: write_device_order writes every byte.
    const auto staged = std::make_unique_for_overwrite<std::byte[]>(t.bytes());
    write_device_order(staged.get(), from, w.N, row_bytes, row_words, lanes);
    t.upload(ctx, staged.get(), t.bytes());
  }
  w.row_words = row_words;
  w.data = t.view().span;
  return t;
}

}  // namespace

GemmWeightTensors upload_weight_f32(Context& ctx, const float* w, int64_t N, int64_t K, const std::string& name) {
  GemmWeightTensors t;
  t.weight = base_weight(WeightFormat::F32, N, K);
  t.data = upload_rows(ctx, t.weight, w, size_t(K) * 4, DType::F32, name);
  return t;
}

GemmWeightTensors upload_weight_f16(Context& ctx, const uint16_t* h, int64_t N, int64_t K, const std::string& name) {
  GemmWeightTensors t;
  t.weight = base_weight(WeightFormat::F16, N, K);
  t.data = upload_rows(ctx, t.weight, h, size_t(K) * 2, DType::F16, name);
  return t;
}

GemmWeightTensors upload_weight_i8(Context& ctx, const int8_t* q, const float* scale, const float* mean, int64_t N,
                                   int64_t K, const std::string& name) {
  GemmWeightTensors t;
  t.weight = base_weight(WeightFormat::I8, N, K);
  t.data = upload_rows(ctx, t.weight, q, size_t(K), DType::I8, name);
  std::vector<float> chan(scale, scale + N);
  if (mean) chan.insert(chan.end(), mean, mean + N);
  t.channel = Tensor::from_host(ctx, {int64_t(chan.size())}, chan.data(), name + ".scale");
  t.weight.channel = t.channel.view().span;
  t.weight.has_mean = mean != nullptr;
  return t;
}

namespace {

// A grouped format (int8g, int4): `bytes_per_row` of values per row in `dtype`, then one 32-bit
// word per (row, group of `group_size` along K), read by the kernels as R32UI texels.
GemmWeightTensors upload_grouped(Context& ctx, WeightFormat f, const void* rows, size_t bytes_per_row, DType dtype,
                                 const void* group_words, int64_t N, int64_t K, int64_t group_size,
                                 int64_t group_multiple, const char* what, const std::string& name) {
  require(group_size > 0 && group_size % group_multiple == 0, what,
          "group size must be a positive multiple of " + std::to_string(group_multiple) + ", got " +
              std::to_string(group_size));
  GemmWeightTensors t;
  t.weight = base_weight(f, N, K);
  t.weight.group_size = group_size;
  t.weight.n_groups = (K + group_size - 1) / group_size;
  t.data = upload_rows(ctx, t.weight, rows, bytes_per_row, dtype, name);
  t.groups = Tensor(ctx, {N, t.weight.n_groups}, DType::I32, name + ".groups");
  t.groups.upload(ctx, group_words, size_t(N * t.weight.n_groups) * 4);
  t.weight.groups = t.groups.view().span;
  return t;
}

}  // namespace

GemmWeightTensors upload_weight_i8g(Context& ctx, const int8_t* q, const float* scales, int64_t N, int64_t K,
                                    int64_t group_size, const std::string& name) {
  // Multiples of 16: a rotate or coopmat step dequantises one 16-value texel with one scale. The
  // fp32 scales are bit-cast back by the kernels.
  return upload_grouped(ctx, WeightFormat::I8G, q, size_t(K), DType::I8, scales, N, K, group_size, 16,
                        "upload_weight_i8g", name);
}

GemmWeightTensors upload_weight_i4(Context& ctx, const uint8_t* packed, const uint32_t* group_params, int64_t N,
                                   int64_t K, int64_t group_size, const std::string& name) {
  return upload_grouped(ctx, WeightFormat::I4, packed, size_t((K + 1) / 2), DType::U8, group_params, N, K, group_size,
                        32, "upload_weight_i4", name);
}

}  // namespace vge::ops
