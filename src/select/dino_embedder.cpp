#include "select/dino_embedder.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "io/pil_resize.h"
#include "io/safetensors.h"
#include "runtime/recorder.h"
#include "vggt_edge/error.h"

namespace vge::select {

namespace {
constexpr const char* kPrefix = "aggregator.patch_embed";
}  // namespace

DinoEmbedder::DinoEmbedder(const std::filesystem::path& weights, const model::VggtConfig& cfg, Pooling pooling,
                           int resolution)
    : cfg_(cfg), pooling_(pooling), resolution_(resolution) {
  if (resolution < 14 || resolution % 14) throw Error("DINOv2 resolution must be a multiple of 14, got " + std::to_string(resolution));
  auto file = std::make_shared<io::SafetensorsFile>(weights);
  if (!file->contains(std::string(kPrefix) + ".cls_token"))
    throw Error(weights.string() + ": no " + kPrefix + ".* tensors (a VGGT checkpoint is needed for DINOv2 embeddings)");
  weights_ = std::make_unique<model::Weights>(ctx_, file);
  // Only DINO runs here: keep its weights resident when they fit (frames come in batches, and
  // streaming re-reads and re-prepares every weight for every batch: 2x the time per frame for
  // DINOv2-L in fp32 at 224 px, measured). A batch's activations are tens of MB (8 frames of
  // 261 tokens at 224 px, ~200 MB at 518 px): 512 MiB of the budget are left to them.
  uint64_t dino_bytes = 0;
  for (const auto& n : file->names())
    if (n.rfind(kPrefix, 0) == 0) dino_bytes += uint64_t(file->info(n).numel()) * 4;
  const uint64_t budget = ctx_.allocator().stats().budget, reserve = 512ull << 20;
  weights_->set_streaming(dino_bytes + reserve > budget);
  dino_ = std::make_unique<model::DinoVisionTransformer>(*weights_, kPrefix, cfg.dino);
}

std::string DinoEmbedder::name() const {
  return std::string("dinov2-vggt-") + pooling_name(pooling_) + "-" + std::to_string(resolution_);
}

void DinoEmbedder::embed(std::span<const cv::Mat> frames, std::span<float> out) {
  const int64_t F = int64_t(frames.size()), R = resolution_, C = dim();
  if (F == 0) return;
  std::vector<float> images(size_t(F) * 3 * R * R);
  for (int64_t f = 0; f < F; ++f) {
    cv::Mat rgb;
    cv::cvtColor(frames[f], rgb, cv::COLOR_BGR2RGB);
    if (!rgb.isContinuous()) rgb = rgb.clone();
    const int w = rgb.cols, h = rgb.rows;
    const double s = double(R) / std::min(w, h);
    const int nw = std::max<int>(int(R), int(std::lround(w * s))), nh = std::max<int>(int(R), int(std::lround(h * s)));
    std::vector<uint8_t> src(rgb.data, rgb.data + size_t(w) * h * 3);
    const auto resized = io::pil_resize_bicubic(src, w, h, nw, nh);
    const int x0 = (nw - int(R)) / 2, y0 = (nh - int(R)) / 2;  // centre crop
    for (int c = 0; c < 3; ++c)
      for (int64_t y = 0; y < R; ++y)
        for (int64_t x = 0; x < R; ++x)
          images[((size_t(f) * 3 + c) * R + y) * R + x] = resized[(size_t(y + y0) * nw + x + x0) * 3 + c] / 255.0f;
  }
  Tensor t = Tensor::from_host(ctx_, {F, 3, R, R}, images.data(), "embed.images");
  Recorder rec(ctx_);
  Tensor x = dino_->forward(rec, t);  // [F, 1 + registers + P, C], final norm applied
  const auto xh = x.to_host(ctx_);
  const int64_t T = x.shape()[1], first_patch = dino_->special_tokens();
  for (int64_t f = 0; f < F; ++f) {
    float* e = out.data() + f * C;
    if (pooling_ == Pooling::Cls) {
      std::copy_n(xh.data() + f * T * C, C, e);
    } else {
      std::fill(e, e + C, 0.f);
      for (int64_t t2 = first_patch; t2 < T; ++t2)
        for (int64_t c = 0; c < C; ++c) e[c] += xh[(f * T + t2) * C + c];
      for (int64_t c = 0; c < C; ++c) e[c] /= float(T - first_patch);
    }
    double n = 0;
    for (int64_t c = 0; c < C; ++c) n += double(e[c]) * e[c];
    const float inv = n > 0 ? float(1.0 / std::sqrt(n)) : 0.f;
    for (int64_t c = 0; c < C; ++c) e[c] *= inv;
  }
}

}  // namespace vge::select
