#pragma once
// Embeddings on disk: a minimal, self-contained safetensors file holding one F32
// tensor `embeddings` [N, D], with the embedding method and the frame names in
// `__metadata__` ("embedding": method, "frames": JSON array of names). Written so
// selection can rerun without re-embedding (`--embeddings-out` / `--embeddings`).
// Only what selection needs; the strict general reader is io/safetensors (model issue).
#include <filesystem>

#include "select/embeddings.h"

namespace vge::select {

// Atomic write (io::AtomicFile): the file appears only when complete.
void write_embeddings(const std::filesystem::path& path, const Embeddings& e);

// Throws vge::Error naming the file and the problem (not safetensors, no `embeddings`
// tensor, not F32 [N, D], truncated, non-finite values).
Embeddings read_embeddings(const std::filesystem::path& path);

}  // namespace vge::select
