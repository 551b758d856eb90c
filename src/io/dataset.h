#pragma once
// Posed image datasets for evaluation:
//  * ETH3D-SLAM / TUM RGB-D folders: rgb.txt (required), depth.txt,
//    groundtruth.txt (TUM trajectory, camera-to-world) and calibration.txt
//    ("fx fy cx cy"), all optional except rgb.txt. Each rgb frame gets the
//    ground truth and depth associated with its timestamp (io/trajectory_association.h).
//  * Plain image folders: *.jpg / *.png sorted by name, timestamp = index, no pose.
// Image files are not opened here; whoever decodes them reports a missing one.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "io/pose_conventions.h"
#include "io/trajectory.h"
#include "io/trajectory_association.h"

namespace vge::io {

struct DatasetFrame {
  double timestamp = 0;
  std::filesystem::path image;
  std::optional<std::filesystem::path> depth;
  std::optional<CameraToWorld> gt;
};

struct Dataset {
  std::filesystem::path root;
  std::optional<PinholeIntrinsics> intrinsics;
  std::vector<DatasetFrame> frames;  // rgb.txt order
  std::optional<Trajectory> groundtruth;  // the full file, before association

  size_t frames_with_gt() const;
  // The frames that have ground truth, as a trajectory stamped by frame timestamp.
  Trajectory gt_at_frames() const;
};

// "fx fy cx cy" on the first non-comment line; IoError naming file:line otherwise.
PinholeIntrinsics read_calibration(const std::filesystem::path& file);

Dataset read_slam_dataset(const std::filesystem::path& folder, const AssociationOptions& options = {});
Dataset read_image_folder(const std::filesystem::path& folder);
// A folder with rgb.txt is a SLAM dataset; otherwise its images (or those of images/).
Dataset open_dataset(const std::filesystem::path& folder, const AssociationOptions& options = {});

}  // namespace vge::io
