#include "ops/gemm.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <utility>

#include "ops/common.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"

namespace vge::ops {

const char* gemm_kernel_name(GemmKernel k) {
  switch (k) {
    case GemmKernel::Rotate: return "rotate";
    case GemmKernel::CoopMat: return "coopmat";
    case GemmKernel::Tiled: return "tiled";
    case GemmKernel::KSplit: return "ksplit";
  }
  return "?";
}

namespace {

// Threads per side of a tiled workgroup and its K-slice.
constexpr uint32_t kTiledBK = 16;

uint32_t tiled_wg(const Context& ctx) { return ctx.caps().max_workgroup_invocations >= 256 ? 16 : 8; }

// Mesa's major version from driverInfo ("Mesa 25.0.7-2+deb13u1 (LLVM 19.1.7)"), 0 if not Mesa.
int mesa_major(const DeviceCaps& caps) {
  int major = 0;
  return std::sscanf(caps.driver_info.c_str(), "Mesa %d.", &major) == 1 ? major : 0;
}

// Register tiles measured best on llvmpipe (8 lanes, AVX-512 Zen 4, 1374x1024x1024, best of 2
// medians of 3: the issue-3 notes). Every texel fetch is a call of ~45 instructions, so tiles
// are as large as the JIT keeps in registers, and where that ends moves between Mesa/LLVM
// versions, not monotonically: Mesa 25.0 runs fp32 16x16 at 6.8 GFLOP/s and 8x4 at 23 (its
// 16x16 accumulators go to scratch memory). A tile also costs LLVM compile time on a user's
// first run (issue 15), which grows faster than the tile: on Mesa 22.3 (2072x1024x{1024,4096},
// GFLOP/s and first-dispatch compile seconds)
//          16x16         8x16          16x8         8x8
//   f32    44-50  18 s   44-50   6 s   32-40  5 s   35-39  2 s
//   int8   38-44  50 s   47-49  12 s   38-56  8 s   39-54  3 s
//   f16    47-58  15 s   45-62   6 s   46-61  5 s   39-46  3 s
//   int4   --            46      5 s   40     6 s   37     2 s
// so 8x16 (TM rows x TN column sets) for every format there. At 16 lanes (LP_NATIVE_VECTOR_WIDTH=512,
// which runtime/llvmpipe_width.h sets on AVX-512 hosts; 1374x3072x1024, GFLOP/s of 2-3 runs, 256-bit
// figures of the same runs in brackets; compile seconds alike at both widths)
//          16x16              8x16               16x8               8x8
//   f32    49-56 (46-48) 16 s  37-43 (39-47)  6 s  44    (41)          34 (38)
//   int8   --                  49-61 (40-51) 11 s  54-58 (39-52) 11 s  45-54 (40-48)
//   f16    --                  47-61 (42-57)  6 s  --                  43-44 (43-48)
//   int4   52-61 (38-48)       46-54 (36-42)       43-50 (34-44)
//   int8g  --                  47    (38)          46-48 (39)
// so fp32 takes 16x16 there (+30 %, 10 s more compile once per machine); the rest keep 8x16.
GemmTile default_rotate_tile(WeightFormat f, const DeviceCaps& caps) {
  const int mesa = mesa_major(caps);
  if (mesa > 0 && mesa < 23 && caps.subgroup_size >= 16 && f == WeightFormat::F32) return {16, 16};
  if (mesa >= 23 && mesa <= 25) return {8, 4};  // measured on 25.0.7 (LLVM 19); 23-24 unmeasured
  if (mesa >= 26) {                             // measured on 26.2.6 (LLVM 22)
    if (f == WeightFormat::I8) return {8, 16};
    return {16, 16};
  }
  return {8, 16};  // Mesa 22.3.6 (LLVM 15), Debian 12; also where the driver is not Mesa
}

// A workgroup of the rotate kernel computes TN·S columns whatever N is, so a narrow layer -- the DPT
// heads' output convs, 256 → 128 at a quarter of the image and 128 → 32 at full resolution, the
// heaviest convs of the heads -- would spend most of its FMAs on padding (N = 32 at 16 lanes × 16
// column sets: 7/8 of them). TN is halved while the halved tile still covers N: at most one more
// pipeline per tile a model's narrow layers use, each smaller (faster to compile) than the default.
GemmTile narrow_rotate_tile(GemmTile t, int64_t N, uint32_t S) {
  while (t.tn > 1 && int64_t(t.tn / 2) * S >= N) t.tn /= 2;
  return t;
}

// X is read as vec4 texels (RGBA32F): rows must be whole texels.
bool rotate_supported(const Context& ctx, int64_t K) { return ctx.caps().subgroup_basic && K % 4 == 0; }

// The cooperative-matrix kernel's workgroup: kCoopWGM × kCoopWGN subgroups, each holding
// TM×TN accumulator matrices; a K-slice of kCoopBK values (whole weight texels of every format).
constexpr uint32_t kCoopWGM = 2, kCoopWGN = 2, kCoopBK = 32;
const GemmTile kCoopDefaultTile{2, 2};

uint64_t coopmat_shared_bytes(const CoopMatShape& s, const GemmTile& t) {
  const uint64_t bm = uint64_t(kCoopWGM) * t.tm * s.m, bn = uint64_t(kCoopWGN) * t.tn * s.n;
  return (bm + bn) * (kCoopBK + 8) * 2 + uint64_t(kCoopWGM) * kCoopWGN * s.m * s.n * 4;  // see the shader
}

// The device's fp16×fp16+fp32 shape the kernel takes (16×16×16 where offered), or why none fits.
std::string choose_coopmat_shape(const Context& ctx, int64_t K, const GemmTile& tile, CoopMatShape* out) {
  const auto& c = ctx.caps();
  if (!c.cooperative_matrix) return c.name + " has no usable VK_KHR_cooperative_matrix (with the Vulkan memory model and fp16 math)";
  if (K % 4 != 0) return "needs K % 4 == 0 (K=" + std::to_string(K) + ")";
  // The shader maps gl_SubgroupID to sub-tiles: its subgroups must have the size it was built for.
  if (!c.subgroup_basic || (c.min_subgroup_size != c.max_subgroup_size && !c.subgroup_size_control))
    return c.name + " cannot fix the subgroup size of a compute shader (needs subgroup size control)";
  if (uint64_t(c.subgroup_size) * kCoopWGM * kCoopWGN > c.max_workgroup_invocations)
    return "4 subgroups exceed the device's workgroup size";
  const CoopMatShape* best = nullptr;
  for (const auto& s : c.coopmat_f16_f32) {
    if (s.k == 0 || kCoopBK % s.k != 0 || coopmat_shared_bytes(s, tile) > c.max_shared_memory) continue;
    if (!best || (s.m == 16 && s.n == 16 && s.k == 16)) best = &s;
  }
  if (!best) return c.name + " reports no subgroup fp16 x fp16 + fp32 shape with K dividing 32 whose tile fits shared memory";
  *out = *best;
  return "";
}

}  // namespace

GemmPlan gemm_plan(const Context& ctx, WeightFormat format, int64_t K, bool residual, DType x) {
  GemmPlan p;
  p.lanes = subgroup_width(ctx);
  const bool cpu = ctx.caps().vk_type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  const bool rotate_ok = rotate_supported(ctx, K);
  const std::string coop_why = choose_coopmat_shape(ctx, K, kCoopDefaultTile, &p.coopmat);
  // On CPU devices the register-blocked rotate kernel wins, cooperative matrix or not (lavapipe
  // emulates it lane by lane). The coopmat kernel stages X and Ŵ as fp16: exact for an fp16 X
  // with fp16 or int8 weights, a rounding the caller must allow otherwise.
  const bool fp16_exact = x == DType::F16 && (format == WeightFormat::F16 || format == WeightFormat::I8);
  const KernelOptions& options = ctx.kernel_options();
  const bool allow_fp16 = options.gemm_fp16_operands;  // VGGT_EDGE_GEMM_PRECISION=fp16
  const bool coop_auto = coop_why.empty() && (fp16_exact || allow_fp16);
  p.kernel = cpu && rotate_ok ? GemmKernel::Rotate : coop_auto ? GemmKernel::CoopMat : GemmKernel::Tiled;
  if (options.gemm_kernel) {  // VGGT_EDGE_GEMM_KERNEL
    switch (*options.gemm_kernel) {
      case GemmKernel::Rotate:
        if (!rotate_ok)
          throw Error("VGGT_EDGE_GEMM_KERNEL=rotate: needs K % 4 == 0 (K=" + std::to_string(K) + ")");
        break;
      case GemmKernel::CoopMat:
        if (!coop_why.empty()) throw Error("VGGT_EDGE_GEMM_KERNEL=coopmat: " + coop_why);
        break;
      case GemmKernel::Tiled: break;
      case GemmKernel::KSplit:
        if (format != WeightFormat::F32 || residual)
          throw Error("VGGT_EDGE_GEMM_KERNEL=ksplit: fp32 weights without residual epilogue only");
        break;
    }
    p.kernel = *options.gemm_kernel;
  }
  p.tile = p.kernel == GemmKernel::Rotate    ? default_rotate_tile(format, ctx.caps())
           : p.kernel == GemmKernel::CoopMat ? kCoopDefaultTile
                                             : GemmTile{4, 4};
  if (options.gemm_tile) {  // VGGT_EDGE_GEMM_TILE
    const GemmTile t = *options.gemm_tile;
    const std::string text = std::to_string(t.tm) + "x" + std::to_string(t.tn);
    const unsigned limit = p.kernel == GemmKernel::CoopMat ? 16 : 256;
    if (uint64_t(t.tm) * t.tn > limit)
      throw Error("VGGT_EDGE_GEMM_TILE=" + text + ": expected TMxTN with TM*TN <= " + std::to_string(limit) +
                  " for the " + gemm_kernel_name(p.kernel) + " kernel, e.g. " +
                  (p.kernel == GemmKernel::CoopMat ? "2x2" : "8x4"));
    p.tile = t;
    const uint64_t shared = p.kernel == GemmKernel::CoopMat ? coopmat_shared_bytes(p.coopmat, p.tile) : 0;
    if (shared > ctx.caps().max_shared_memory)
      throw Error("VGGT_EDGE_GEMM_TILE=" + text + ": the coopmat tile needs " + std::to_string(shared) +
                  " bytes of shared memory, the device has " + std::to_string(ctx.caps().max_shared_memory));
  }
  return p;
}

namespace {

void check_rows_of(const TensorView& t, int64_t M, int64_t N, const char* what) {
  require(!t.shape.empty() && t.shape.back() == N && leading_rows(t) == M, "linear",
          std::string(what) + " " + shape_string(t.shape) + " must be [" + std::to_string(M) + ", " +
              std::to_string(N) + "]");
}

// Activation storage: X fp32 or fp16 (a texel view either way: the sampler converts), Y fp32
// or fp16 (the _yf16 shader variants), R in Y's dtype (it may be Y itself). Accumulation and the
// epilogue are fp32 in every case; an fp16 Y is rounded once, at the store.
void check_activation_dtypes(const Context& ctx, const TensorView& x, const TensorView& y, const TensorView* r) {
  auto ok = [](DType t) { return t == DType::F32 || t == DType::F16; };
  require(ok(x.dtype) && ok(y.dtype) && (!r || r->dtype == y.dtype), "linear",
          std::string("activations x ") + dtype_name(x.dtype) + ", y " + dtype_name(y.dtype) +
              (r ? std::string(", residual ") + dtype_name(r->dtype) : std::string()) +
              " are not supported: x and y F32 or F16, the residual in y's dtype");
  const auto& caps = ctx.caps();
  // An F16 x without fp16 texel formats is read from a storage buffer (linear's storage reads).
  require(y.dtype != DType::F16 || caps.storage_16bit, "linear",
          "F16 y needs storageBuffer16BitAccess, which " + caps.name + " lacks");
}

std::string shader_name(const GemmPlan& p, WeightFormat f, int64_t K, bool packed, bool y_f16) {
  const char* yf = y_f16 ? "_yf16" : "";
  switch (p.kernel) {
    case GemmKernel::Rotate:
      return std::string("gemm_rotate_") + weight_format_name(f) + (packed ? "_packed" : "") + yf;
    case GemmKernel::CoopMat: return std::string("gemm_coopmat_") + weight_format_name(f) + yf;
    case GemmKernel::Tiled: return std::string("gemm_tiled_") + weight_format_name(f) + yf;
    case GemmKernel::KSplit: return K % 4 == 0 ? "gemm_f32_vec4" : "gemm_f32";
  }
  return "";
}

// Rotate, coopmat and tiled bindings (shaders/common/gemm_bindings.glsl); 8, the int8 row sums, is unused by tiled.
const std::vector<BindingKind> kRotateTiledBindings = {
    BindingKind::UniformTexel, BindingKind::UniformTexel, BindingKind::UniformTexel, BindingKind::Storage, BindingKind::Storage,
    BindingKind::Storage,      BindingKind::Storage,      BindingKind::Storage,      BindingKind::Storage};

// Mirrors the push block of gemm_row_sum.comp.
struct RowSumPush {
  uint32_t M;
  uint32_t texels;
};

// The storage-read variant's suffix: "_sr", "_sr_xf16" for an fp16 X (the texel path converts
// fp16 in the sampler and needs no variant).
std::string x_reads_suffix(bool storage_reads, bool x_f16) {
  return std::string(reads_suffix(storage_reads)) + (storage_reads && x_f16 ? "_xf16" : "");
}

// sums[m] = Σk X[m, k] for the M rows of one chunk (X as vec4 texels or storage, K % 4 == 0).
void record_row_sums(Recorder& rec, const BufferSpan& x, VkFormat xfmt, bool storage_reads, bool x_f16, int64_t M,
                     int64_t K, const BufferSpan& sums, uint64_t x_bytes) {
  constexpr uint32_t kRows = 8;  // rows per workgroup
  Context& ctx = rec.ctx();
  const uint32_t S = subgroup_width(ctx);
  const Kernel& k = ctx.kernel({"gemm_row_sum" + x_reads_suffix(storage_reads, x_f16),
                                {read_binding(storage_reads), BindingKind::Storage}, sizeof(RowSumPush), {S, kRows}, S});
  const RowSumPush p{uint32_t(M), uint32_t(K / 4)};
  rec.dispatch(k, {Binding(x, xfmt), sums}, p, {ceil_div(M, kRows)},
               {"row_sum", std::to_string(M) + "x" + std::to_string(K), double(M) * K,
                double(x_bytes) * M * K + 4.0 * M});
}

// Texel views: rotate and coopmat read X and weight rows 16 bytes at a time, tiled and
// ksplit-scalar a word at a time.
VkFormat weight_view_format(const GemmPlan& plan, WeightFormat f, int64_t K) {
  const bool f32 = f == WeightFormat::F32;
  if (plan.kernel == GemmKernel::Rotate || plan.kernel == GemmKernel::CoopMat || (plan.kernel == GemmKernel::KSplit && K % 4 == 0))
    return f32 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32G32B32A32_UINT;
  return f32 ? VK_FORMAT_R32_SFLOAT : VK_FORMAT_R32_UINT;
}

// X: rotate and coopmat read vec4 texels, tiled one value per texel; an fp16 view converts to
// fp32 on fetch.
VkFormat x_view_format(const GemmPlan& plan, bool x_f16) {
  if (plan.kernel == GemmKernel::Rotate || plan.kernel == GemmKernel::CoopMat)
    return x_f16 ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
  return x_f16 ? VK_FORMAT_R16_SFLOAT : VK_FORMAT_R32_SFLOAT;
}

// Storage reads where a texel view of W, of the int4 group table or of the smallest X chunk
// (`rows` rows) would exceed maxTexelBufferElements, or where an fp16 X has no fp16 texel format.
// rows: the fewest rows of x a chunk holds; M: all of them.
bool needs_storage_reads(const Context& ctx, const GemmPlan& plan, const GemmWeight& w, bool x_f16, int64_t rows,
                         int64_t M, int64_t K) {
  if (x_f16 && !ctx.caps().texel_f16) return true;
  // The bound sizes (a weight packed for the rotate kernel is longer than N rows).
  const uint64_t w_bytes = w.data.size, g_bytes = w.groups.size, x_row = uint64_t(K) * (x_f16 ? 2 : 4);
  const VkFormat xf = x_view_format(plan, x_f16);
  // Texel views smaller than storage bindings (65,536 texels, 1 MiB, on Mali and MoltenVK against
  // 128 MiB or more): an x past one view would split into chunks of a few hundred rows (VGGT-1B at
  // 32 frames: 384k dispatches per forward instead of 26k); storage reads bind it in one.
  if (texel_views_smaller_than_storage(ctx) && !texel_view_fits(ctx, uint64_t(M) * x_row, xf)) return true;
  return !texel_view_fits(ctx, w_bytes, weight_view_format(plan, w.format, K)) ||
         !texel_view_fits(ctx, g_bytes, VK_FORMAT_R32_UINT) || !texel_view_fits(ctx, uint64_t(rows) * x_row, xf);
}

}  // namespace

void linear(Recorder& rec, const TensorView& x, const GemmWeight& w, const TensorView* bias, const TensorView& y,
            const LinearEpilogue& epi) {
  const int64_t N = w.N, K = w.K;
  require(!x.shape.empty() && x.shape.back() == K, "linear",
          "x " + shape_string(x.shape) + " does not end in K=" + std::to_string(K) + " of weight [" +
              std::to_string(N) + ", " + std::to_string(K) + "]");
  const int64_t M = leading_rows(x);
  check_rows_of(y, M, N, "y");
  if (bias) {
    require_f32(*bias, "linear", "bias");
    require(bias->numel() == N, "linear", "bias must have " + std::to_string(N) + " elements");
  }
  if (epi.gamma) {
    require_f32(*epi.gamma, "linear", "gamma");
    require(epi.gamma->numel() == N, "linear", "gamma must have " + std::to_string(N) + " elements");
  }
  if (epi.residual) check_rows_of(*epi.residual, M, N, "residual");
  check_activation_dtypes(rec.ctx(), x, y, epi.residual);
  if (M == 0 || N == 0) return;
  require(K > 0, "linear", "K must be positive");
  require(w.data.size >= uint64_t(N * w.row_words) * 4, "linear", "weight data smaller than its shape");

  Context& ctx = rec.ctx();
  const auto& caps = ctx.caps();
  GemmPlan plan = gemm_plan(ctx, w.format, K, epi.residual != nullptr, x.dtype);
  if (plan.kernel == GemmKernel::Rotate && !ctx.kernel_options().gemm_tile)  // a forced tile is kept
    plan.tile = narrow_rotate_tile(plan.tile, N, plan.lanes);
  const bool x_f16 = x.dtype == DType::F16, y_f16 = y.dtype == DType::F16;
  // Chunks of align_rows rows keep every chunk offset a multiple of 256 bytes: 16 rows (32 with a
  // 2-byte operand) for rows of 4 or more elements, more for narrower ones (a DPT head's last 1×1
  // conv has rows of 2 floats: 32 rows).
  const uint64_t xsize = dtype_size(x.dtype), ysize = dtype_size(y.dtype);
  const int64_t align_rows = std::max({256 / (4 * int64_t(std::min(xsize, ysize))), rows_to_256_bytes(uint64_t(K) * xsize),
                                       rows_to_256_bytes(uint64_t(N) * ysize)});
  require(plan.kernel != GemmKernel::KSplit || (!x_f16 && !y_f16), "linear",
          std::string("the ksplit kernel takes F32 activations only (x ") + dtype_name(x.dtype) + ", y " +
              dtype_name(y.dtype) + ")");
  require(w.packed_lanes == 0 || (plan.kernel == GemmKernel::Rotate && plan.lanes == w.packed_lanes), "linear",
          "weight packed for the " + std::to_string(w.packed_lanes) + "-lane rotate kernel, but this call runs " +
              gemm_kernel_name(plan.kernel) + " (upload weights after choosing VGGT_EDGE_GEMM_KERNEL)");
  const bool storage_reads = needs_storage_reads(ctx, plan, w, x_f16, std::min(M, align_rows), M, K);
  if (storage_reads) {
    // The cooperative-matrix kernel (prebuilt SPIR-V, tested on Mesa 26 only) and the ksplit
    // comparison kernel read texel buffers only: the tiled kernel serves such devices instead.
    const bool forced = ctx.kernel_options().gemm_kernel.has_value();
    require(!forced || (plan.kernel != GemmKernel::CoopMat && plan.kernel != GemmKernel::KSplit), "linear",
            std::string("VGGT_EDGE_GEMM_KERNEL=") + gemm_kernel_name(plan.kernel) +
                ": reads texel buffers only, and weight [" + std::to_string(N) + ", " + std::to_string(K) +
                "] or x exceeds maxTexelBufferElements (" + std::to_string(caps.max_texel_buffer_elements) +
                ") of " + caps.name + " (use rotate or tiled)");
    if (plan.kernel == GemmKernel::CoopMat) {
      plan.kernel = GemmKernel::Tiled;
      plan.tile = GemmTile{4, 4};
    }
  }
  const VkFormat wfmt = weight_view_format(plan, w.format, K), xfmt = x_view_format(plan, x_f16);
  const uint64_t range_floats = caps.max_storage_buffer_range / 4;
  require(uint64_t(N * w.row_words) <= range_floats, "linear",
          "weight [" + std::to_string(N) + ", " + std::to_string(K) + "] is larger than one binding; split N");

  Groups per_chunk_groups;
  uint32_t rows_per_group = 1;
  KernelSpec spec;
  spec.shader = shader_name(plan, w.format, K, w.packed_lanes != 0, y_f16) + x_reads_suffix(storage_reads, x_f16);
  switch (plan.kernel) {
    case GemmKernel::Rotate:
      spec.bindings = kRotateTiledBindings;
      spec.spec = {plan.lanes, plan.tile.tm, plan.tile.tn};
      spec.required_subgroup_size = plan.lanes;  // one subgroup per workgroup
      per_chunk_groups.x = ceil_div(N, uint64_t(plan.tile.tn) * plan.lanes);
      rows_per_group = plan.tile.tm;
      break;
    case GemmKernel::CoopMat: {
      const CoopMatShape& cm = plan.coopmat;
      spec.bindings = kRotateTiledBindings;
      spec.spec = {plan.lanes * kCoopWGM * kCoopWGN, plan.lanes, cm.m, cm.n, cm.k, kCoopWGM, kCoopWGN,
                   plan.tile.tm, plan.tile.tn, kCoopBK / cm.k};
      // The shader maps subgroups to sub-tiles: exactly the subgroup size it was built for, all
      // lanes active (cooperative-matrix operations take the whole subgroup).
      spec.required_subgroup_size = plan.lanes;
      spec.require_full_subgroups = true;
      per_chunk_groups.x = ceil_div(N, uint64_t(kCoopWGN) * plan.tile.tn * cm.n);
      rows_per_group = kCoopWGM * plan.tile.tm * cm.m;
      break;
    }
    case GemmKernel::Tiled: {
      const uint32_t wg = tiled_wg(ctx);
      spec.bindings = kRotateTiledBindings;  // binding 8 (row sums) unused by the tiled shader
      spec.spec = {wg, plan.tile.tm, plan.tile.tn, kTiledBK};
      require(uint64_t(kTiledBK) * (wg * (plan.tile.tm + plan.tile.tn) + 2) * 4 <= caps.max_shared_memory, "linear",
              "tile does not fit the device's shared memory");
      per_chunk_groups.x = ceil_div(N, uint64_t(wg) * plan.tile.tn);
      rows_per_group = wg * plan.tile.tm;
      break;
    }
    case GemmKernel::KSplit:
      spec.bindings = {BindingKind::UniformTexel, BindingKind::UniformTexel, BindingKind::Storage, BindingKind::Storage};
      spec.spec = {plan.lanes, plan.tile.tm, plan.tile.tn};
      spec.required_subgroup_size = plan.lanes;
      per_chunk_groups.x = ceil_div(N, plan.tile.tn);
      rows_per_group = plan.tile.tm;
      break;
  }
  if (storage_reads)  // X, W and the int4 groups (bindings 0-2) as storage buffers
    for (int b = 0; b < 3; ++b) spec.bindings[b] = BindingKind::Storage;
  spec.push_size = sizeof(GemmPush);
  const Kernel& kern = ctx.kernel(spec);

  // M is split so that X, Y and R chunks each fit one binding (ops/row_chunks.h); chunks of
  // align_rows keep every chunk offset a multiple of 256 bytes, so the kernels index each chunk
  // from 0 (they take no offset).
  // X chunks also stay within maxStorageBufferRange although X is a texel view (whose limit is
  // maxTexelBufferElements): fewer rows per chunk cost nothing measurable and keep every X view
  // inside the range all drivers handle.
  const int64_t max_rows = std::min<int64_t>(
      int64_t(std::min(caps.max_workgroup_count[0], caps.max_workgroup_count[1])) * rows_per_group,
      int64_t(caps.max_storage_buffer_range / xsize) / K);
  require(max_rows >= 1, "linear", "one row of x is larger than a binding");
  uint32_t flags = (bias ? kGemmBias : 0u) | (w.has_mean ? kGemmMean : 0u) | (epi.residual ? kGemmResidual : 0u) |
                   (epi.gamma ? kGemmGamma : 0u) | (epi.act == Activation::Gelu ? kGemmGelu : 0u) |
                   (epi.act == Activation::Relu ? kGemmRelu : 0u);
  const TensorView x2 = x.reshaped({M, K}), y2 = y.reshaped({M, N});
  const TensorView r2 = epi.residual ? epi.residual->reshaped({M, N}) : y2;
  // Unused but bound (formats other than int4): a few words of W, so that its texel view stays
  // within maxTexelBufferElements whatever the weight's size.
  const BufferSpan groups_span = w.groups.size ? w.groups : w.data.sub(0, std::min<uint64_t>(w.data.size, 16));
  const std::string shape = std::to_string(M) + "x" + std::to_string(N) + "x" + std::to_string(K);
  // int8 mean–residual weights on the rotate and coopmat kernels take Σk X per row from a row_sum pass (one
  // buffer of `chunk` rows reused by every chunk: the recorder's barriers order the reuse).
  const bool row_sums = (plan.kernel == GemmKernel::Rotate || plan.kernel == GemmKernel::CoopMat) &&
                        w.format == WeightFormat::I8 && w.has_mean;
  const std::vector<RowChunk> chunks =
      row_chunks(ctx, "linear", M,
                 {rows_of("x", x2, storage_reads ? VK_FORMAT_UNDEFINED : xfmt), rows_of("y", y2), rows_of("residual", r2)},
                 align_rows, max_rows);
  Tensor sums;
  if (row_sums) sums = Tensor(ctx, {chunks.front().rows}, DType::F32, "linear.row_sums");
  for (const RowChunk& c : chunks) {
    const int64_t m = c.rows;
    require(c[0].first == 0 && c[1].first == 0 && c[2].first == 0, "linear",
            "x, y and the residual must start on an offset the device can bind (a view whose first row is not "
            "aligned to minStorageBufferOffsetAlignment)");
    const BufferSpan &ys = c[1].span, &rs = c[2].span;
    // An fp16 X read from storage comes in 32-bit words (pairs of halves): a chunk with an odd
    // number of values ends mid-word, and a word reaching past the binding reads as 0 (robust
    // access). The range is rounded up to whole words; the extra half is the next row's (or the
    // allocator's slack after the tensor) and is never used.
    BufferSpan xs = c[0].span;
    if (storage_reads && x_f16) xs.size = (xs.size + 3) / 4 * 4;
    GemmPush push{uint32_t(m),           uint32_t(N),          uint32_t(K),
                  uint32_t(N),           uint32_t(N),          uint32_t(w.row_words),
                  uint32_t(w.n_groups),  uint32_t(w.group_size), flags};
    Groups g = per_chunk_groups;
    g.y = ceil_div(m, rows_per_group);
    if (plan.kernel == GemmKernel::Rotate) std::swap(g.x, g.y);  // rotate walks M along x (see the shader)
    const DispatchInfo info{"linear", shape + ":" + weight_format_name(w.format) + ":" + gemm_kernel_name(plan.kernel) +
                                          (x_f16 || y_f16 ? std::string(":x") + dtype_name(x.dtype) + ":y" + dtype_name(y.dtype) : ""),
                            2.0 * m * N * K,
                            double(xsize) * m * K + double(w.device_bytes()) + double(ysize) * m * N * (epi.residual ? 2 : 1)};
    if (plan.kernel == GemmKernel::KSplit) {
      rec.dispatch(kern, {Binding(xs, K % 4 == 0 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT),
                          Binding(w.data, wfmt), bias ? bias->span : ys, ys},
                   push, g, info);
      continue;
    }
    const BufferSpan sums_span = row_sums ? sums.view().span.sub(0, uint64_t(m) * 4) : ys;
    if (row_sums) record_row_sums(rec, xs, xfmt, storage_reads, x_f16, m, K, sums_span, xsize);
    rec.dispatch(kern,
                 {Binding(xs, xfmt), Binding(w.data, wfmt), Binding(groups_span, VK_FORMAT_R32_UINT),
                  bias ? bias->span : ys, w.channel.size ? w.channel : ys,
                  epi.gamma ? epi.gamma->span : ys, rs, ys, sums_span},
                 push, g, info);
  }
  if (row_sums) rec.hold(std::move(sums));
}

}  // namespace vge::ops
