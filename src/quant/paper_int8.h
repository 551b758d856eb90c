#pragma once
// The paper's streaming INT8 scheme (`vggt-edge quantize --scheme paper-int8`), as its text
// describes it, kept separate from the engine's int8/int4 file so the two can be compared:
//
//  1. Precision per tensor, first by name: tensors whose name contains one of `fp32_names`
//     (patch embeddings, positional encodings, LayerNorm parameters, the depth and pose heads,
//     biases, tokens) stay FP32; then by statistics: a tensor is quantised only with at least
//     `min_params` values, variance at least `min_variance`, and at most `max_outlier_ratio`
//     of its values beyond `outlier_sigma` standard deviations from its mean.
//  2. Channel axis: the output dim (0) of 2-D weights, the largest dim of higher-order kernels
//     (ties: the first); 1-D tensors use one scale.
//  3. Mean–residual W = μ + R: with E[·] over the tensor, a scalar mean is subtracted when it
//     removes at least `mean_threshold` of E[W²], else a per-channel mean when that one does;
//     otherwise μ = 0. μ is kept FP32.
//  4. Symmetric INT8 on R: s = max|R| / 127 per channel (per tensor with `per_tensor_scale`),
//     q = round(R / s) (half to even, as torch.round).
//  5. Layout: each tensor in its own file, OUT/tensors/<name>.safetensors (INT8: "q" I8 in the
//     tensor's shape, "scale" F32 [C] or [1], optional "mean" F32 [C] or [1]; FP32: "value"),
//     plus OUT/manifest.json with every decision and the totals.
//  6. Reconstruction (reconstruct_paper_int8): Ŵ = q·s + μ, stored FP16 for the quantised
//     tensors and FP32 for the sensitive ones, as one checkpoint the engine loads like any other.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vge::quant {

struct PaperInt8Options {
  std::vector<std::string> fp32_names = {"patch_embed", "pos_embed", "norm", "depth_head", "camera_head",
                                         "bias", "token"};
  int64_t min_params = 1 << 20;
  double min_variance = 1e-12;
  double outlier_sigma = 6.0;
  double max_outlier_ratio = 1e-3;
  double mean_threshold = 0.1;
  bool per_tensor_scale = false;
  bool overwrite = false;  // replace an earlier paper-int8 folder (manifest.json marks it)
  std::function<void(size_t, size_t, const std::string&)> progress;
};

struct PaperInt8Report {
  int64_t total_params = 0, int8_params = 0, fp32_params = 0;
  size_t tensors = 0, int8_tensors = 0;
  uint64_t disk_bytes = 0;  // every tensor file + the manifest
  double seconds = 0;
};

PaperInt8Report quantize_paper_int8(const std::filesystem::path& in, const std::filesystem::path& out_dir,
                                    const PaperInt8Options& options);

// OUT (a paper-int8 folder) → one safetensors checkpoint of Ŵ (FP16 for INT8 tensors, FP32 else).
void reconstruct_paper_int8(const std::filesystem::path& dir, const std::filesystem::path& out_file,
                            bool overwrite = false);

}  // namespace vge::quant
