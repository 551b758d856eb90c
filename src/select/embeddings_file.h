#pragma once
// Embeddings on disk: a safetensors file holding one F32 tensor `embeddings` [N, D],
// with the embedding method and the frame names in `__metadata__`
// ("embedding": method, "frames": JSON array of names). Selection reruns without
// re-embedding (`--embeddings-out E` / `--embeddings E`). Built on io/safetensors.
#include <filesystem>

#include "io/safetensors.h"
#include "select/embeddings.h"

namespace vge::select {

// Atomic write: the file appears only when complete.
void write_embeddings(const std::filesystem::path& path, const Embeddings& e, bool overwrite = false);

// Throws vge::Error naming the file and the problem (not safetensors, no `embeddings`
// tensor, not [N, D], non-finite values). F16/BF16 files are widened to F32.
Embeddings read_embeddings(const std::filesystem::path& path);
// The same on an open file (SafetensorsFile::view: tests, tools/fuzz.sh); messages name file.path().
Embeddings read_embeddings(const io::SafetensorsFile& file);

}  // namespace vge::select
