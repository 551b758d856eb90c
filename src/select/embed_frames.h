#pragma once
// Streams a frame source through an embedder in the embedder's batch size, so only
// one batch of decoded frames is in memory at a time (videos of any length).
#include <functional>

#include "io/frames.h"
#include "select/embedder.h"
#include "select/embeddings.h"

namespace vge::select {

// progress(frames embedded so far) after each batch; may be null.
Embeddings embed_frames(io::FrameSource& source, Embedder& embedder,
                        const std::function<void(int64_t)>& progress = nullptr);

}  // namespace vge::select
