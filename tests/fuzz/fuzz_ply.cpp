// Fuzz target: the bytes as a .ply point cloud (binary little-endian, `eval` point-cloud
// metrics) -> io::parse_ply, the in-memory body of io::read_ply.
#include "fuzz_util.h"
#include "io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto cloud = vge::io::parse_ply(vge::fuzz::as_text(data, size), "fuzz.ply");
    if ((!cloud.rgb.empty() && cloud.rgb.size() != cloud.size()) ||
        (!cloud.confidence.empty() && cloud.confidence.size() != cloud.size()))
      __builtin_trap();  // the reader promises one colour / confidence per point or none
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
