// Fuzz target: the bytes as an embeddings file (`select --embeddings E`: a safetensors file
// with an F32 [N, D] tensor and frame names in its metadata) -> io::SafetensorsFile::view ->
// select::read_embeddings.
#include "fuzz_util.h"
#include "select/embeddings_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto file = vge::io::SafetensorsFile::view("fuzz-embeddings.safetensors", vge::fuzz::as_bytes(data, size));
    const auto e = vge::select::read_embeddings(file);
    if (e.n > 0) (void)e.row(e.n - 1);
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
