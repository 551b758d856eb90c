#pragma once
// TUM trajectory files: one "timestamp tx ty tz qx qy qz qw" per line, '#'
// comments, camera-to-world (see io/pose_conventions.h). Read for ground truth and
// estimates, written for every trajectory vggt-edge outputs.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "io/pose_conventions.h"

namespace vge::io {

struct Trajectory {
  std::vector<double> stamps;          // seconds (or frame index for index-stamped datasets)
  std::vector<CameraToWorld> poses;    // same length as stamps
  size_t size() const { return stamps.size(); }
  bool empty() const { return stamps.empty(); }
  void push_back(double stamp, const CameraToWorld& pose) {
    stamps.push_back(stamp);
    poses.push_back(pose);
  }
};

// Throws IoError naming the file (and "file:line" for a malformed line: not 8
// numbers, a non-finite value, a zero quaternion) and when it holds no pose.
Trajectory read_tum_trajectory(const std::filesystem::path& file);

// Atomic write (io/atomic_file.h); stamps with 6 decimals, poses with 9.
void write_tum_trajectory(const std::filesystem::path& file, const Trajectory& trajectory, bool overwrite = false);

}  // namespace vge::io
