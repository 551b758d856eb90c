// Fuzz target: the bytes as a COLMAP binary model, split at "\n===\n" into cameras.bin,
// images.bin and points3D.bin (the separator itself belongs to no file, unlike the text
// targets' parts, whose last newline is kept; a missing points3D part is an absent file) ->
// io::read_colmap_model (binary, since cameras.bin and images.bin exist), then the model as
// the trajectory `eval` compares.
#include "fuzz_util.h"
#include "io/colmap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto dir = vge::fuzz::scratch_dir() / "colmap_binary";
  static const bool made = std::filesystem::create_directories(dir);
  (void)made;
  std::string_view rest = vge::fuzz::as_text(data, size);
  bool more = true;  // a part is left for the next file
  const char* files[] = {"cameras.bin", "images.bin", "points3D.bin"};
  for (size_t i = 0; i < 3; ++i) {
    if (!more) {
      vge::fuzz::remove_file(dir / files[i]);  // left from the last input
      continue;
    }
    const size_t at = i < 2 ? rest.find(vge::fuzz::kPartSeparator) : std::string_view::npos;
    vge::fuzz::write_file(dir / files[i], rest.substr(0, at));
    more = at != std::string_view::npos;
    if (more) rest.remove_prefix(at + vge::fuzz::kPartSeparator.size());
  }
  try {
    const auto model = vge::io::read_colmap_model(dir);
    (void)vge::io::colmap_trajectory(model);
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
