// Fuzz target: the bytes as a TUM trajectory ("timestamp tx ty tz qx qy qz qw" lines:
// groundtruth.txt, `eval --gt/--est`) -> io::read_tum_trajectory, through a scratch file
// (the reader takes a path), and the poses back to TUM quaternions as the writer does.
#include "fuzz_util.h"
#include "io/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto file = vge::fuzz::scratch_dir() / "trajectory.txt";
  vge::fuzz::write_file(file, vge::fuzz::as_text(data, size));
  try {
    const auto trajectory = vge::io::read_tum_trajectory(file);
    for (const auto& pose : trajectory.poses)
      (void)vge::io::quat_to_xyzw(Eigen::Quaterniond(pose.T.linear()));
    vge::fuzz::accepted();
  } catch (const vge::Error& e) {
    vge::fuzz::rejected(e);
  }
  return 0;
}
