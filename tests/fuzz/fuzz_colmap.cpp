// Fuzz target: the bytes as a COLMAP text model, split at "===" lines into cameras.txt,
// images.txt and points3D.txt (fuzz_util.h; a missing points3D part is an absent file)
// -> io::read_colmap_model, then the model as the trajectory `eval` compares.
#include "fuzz_util.h"
#include "io/colmap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto dir = vge::fuzz::scratch_dir() / "colmap";
  static const bool made = std::filesystem::create_directories(dir);
  (void)made;
  vge::fuzz::write_parts(dir, vge::fuzz::as_text(data, size), {"cameras.txt", "images.txt", "points3D.txt"});
  try {
    const auto model = vge::io::read_colmap_model(dir);
    (void)vge::io::colmap_trajectory(model);
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
