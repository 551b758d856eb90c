// Fuzz target: the bytes as a TUM RGB-D / ETH3D-SLAM folder, split at "===" lines into
// rgb.txt, depth.txt, groundtruth.txt and calibration.txt (fuzz_util.h; missing parts are
// absent files) -> io::read_slam_dataset: the list reader (io/tum_list.h), calibration,
// the trajectory reader and the timestamp association of both (nearest stamp for inputs of
// even length, interpolation for odd).
#include "fuzz_util.h"
#include "io/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto dir = vge::fuzz::scratch_dir() / "dataset";
  static const bool made = std::filesystem::create_directories(dir);
  (void)made;
  vge::fuzz::write_parts(dir, vge::fuzz::as_text(data, size), {"rgb.txt", "depth.txt", "groundtruth.txt", "calibration.txt"});
  try {
    vge::io::AssociationOptions options;
    options.interpolate = size % 2 == 1;
    const auto dataset = vge::io::read_slam_dataset(dir, options);
    (void)dataset.frames_with_gt();
    (void)dataset.gt_at_frames();
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
