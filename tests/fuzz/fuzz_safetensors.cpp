// Fuzz target: the bytes as a whole .safetensors file -> io::SafetensorsFile::view, the
// checks every checkpoint, inputs and embeddings file goes through (length prefix, JSON
// header, dtypes, shapes, offsets, layout); then every accepted tensor is read as float32.
#include "fuzz_util.h"
#include "io/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto file = vge::io::SafetensorsFile::view("fuzz.safetensors", vge::fuzz::as_bytes(data, size));
    for (const auto& [key, value] : file.metadata()) (void)(key.size() + value.size());
    for (const std::string& name : file.names()) {
      const auto& info = file.info(name);
      const auto bytes = file.data(name);
      if (bytes.size() != info.bytes()) __builtin_trap();  // view() promised in-bounds spans
      try {
        (void)file.to_f32(name);  // F32 / F16 / BF16 / F64; the others throw
      } catch (const vge::io::SafetensorsError&) {
      }
    }
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
