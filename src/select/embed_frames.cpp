#include "select/embed_frames.h"

#include <algorithm>
#include "vggt_edge/interrupt.h"

namespace vge::select {

Embeddings embed_frames(io::FrameSource& source, Embedder& embedder, const std::function<void(int64_t)>& progress) {
  Embeddings e;
  e.dim = embedder.dim();
  e.method = embedder.name();
  const size_t batch = size_t(std::max<int64_t>(1, embedder.batch_size()));
  std::vector<cv::Mat> pending;
  auto flush = [&] {
    if (pending.empty()) return;
    const size_t at = e.data.size();
    e.data.resize(at + pending.size() * size_t(e.dim));
    embedder.embed(pending, std::span<float>(e.data.data() + at, pending.size() * size_t(e.dim)));
    pending.clear();
    if (progress) progress(int64_t(e.data.size()) / e.dim);
    throw_if_stopped("embedding frames (" + std::to_string(e.data.size() / size_t(e.dim)) + " done)");
  };
  source.read_all([&](io::Frame& f) {
    pending.push_back(std::move(f.image));
    if (pending.size() == batch) flush();
  });
  flush();
  e.n = int64_t(source.names().size());
  e.names = source.names();
  validate(e, source.input().string());
  return e;
}

}  // namespace vge::select
