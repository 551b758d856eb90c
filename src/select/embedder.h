#pragma once
// Image -> embedding. Selection only needs distances between frames, so anything
// that maps a frame to a fixed-length vector plugs in here:
//   - WeightFreeEmbedder (weightfree_embedder.h): works out of the box, no weights;
//   - the DINOv2 embedder (dino_embedder.h): VGGT's own aggregator.patch_embed (a DINOv2
//     ViT-L/14) run on the GPU, CLS token or mean of patch tokens.
// make_embedder() picks one from the options (weights given: DINOv2).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace vge {
class Context;
}

namespace vge::select {

class Embedder {
 public:
  virtual ~Embedder() = default;
  // Reported in the output and stored in embedding files, e.g. "weightfree-thumb16-hog4x4x9-v1".
  virtual std::string name() const = 0;
  virtual int64_t dim() const = 0;
  // Frames embed() prefers at once: a GPU model batches, the weight-free embedder takes any number.
  virtual int64_t batch_size() const { return 1; }
  // frames: 8-bit 3-channel BGR of any (also mixed) sizes; out: [frames.size(), dim()] row-major.
  virtual void embed(std::span<const cv::Mat> frames, std::span<float> out) = 0;
  // The Vulkan device it runs on, if any (the CLI watches it for first-run shader compilation).
  virtual Context* device() { return nullptr; }
};

// Which token of DINOv2's output stands for the frame.
enum class Pooling { Cls, MeanPatch };

struct EmbedderOptions {
  std::filesystem::path weights;  // empty: the weight-free embedder
  Pooling pooling = Pooling::Cls;
  int resolution = 224;           // short side the frames are resized to for the model (224 or 518)
  std::filesystem::path config;   // model config.json (golden-fixture format); empty: VGGT-1B
};

const char* pooling_name(Pooling p);
Pooling parse_pooling(const std::string& s);  // "cls" | "mean"; throws vge::Error otherwise

// Throws vge::Error when the options ask for something not available.
std::unique_ptr<Embedder> make_embedder(const EmbedderOptions& options);

}  // namespace vge::select
