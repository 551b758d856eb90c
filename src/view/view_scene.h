#pragma once
// What `vggt-edge view` shows, read from a reconstruction folder (`reconstruct --out DIR`):
//   points.ply       the cloud (required)
//   colmap/          the cameras: intrinsics at the original resolution, poses, image names
//   trajectory.tum   the camera path in time order
//   selection.json   where each frame's image is (its thumbnail); a video's frames are in images/
//   eval.json + groundtruth.tum   with ground truth: the ground-truth cameras, brought into the
//                    reconstruction's frame by inverting eval.json's Sim(3) alignment
// Only points.ply is required; what is absent is simply not drawn.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/frames.h"
#include "io/ply.h"
#include "io/pose_conventions.h"

namespace vge::view {

struct ViewCamera {
  std::string name;  // COLMAP image name (the frame's export name)
  int width = 0, height = 0;
  io::PinholeIntrinsics intrinsics;
  io::CameraToWorld pose;           // in the reconstruction's frame
  std::optional<double> stamp;      // trajectory.tum / groundtruth.tum time stamp
  std::filesystem::path image;      // the frame's image; empty when it could not be found
};

struct ViewScene {
  std::filesystem::path dir;
  io::PointCloud cloud;                          // as points.ply holds it
  std::vector<ViewCamera> cameras;               // estimated, in frame order
  std::vector<Eigen::Vector3d> trajectory;       // camera centres in time order
  std::vector<ViewCamera> ground_truth;          // aligned into the reconstruction's frame
  std::optional<double> ate_rmse;                // eval.json's, in ground-truth units
  std::vector<std::string> files;                // what was read, relative to dir
};

// Throws vge::Error naming DIR when it is not a folder with points.ply, io::IoError naming the
// file when one is unreadable or malformed. A frame image that cannot be found is a warning.
ViewScene load_view_scene(const std::filesystem::path& dir, const io::WarningSink& warn);

}  // namespace vge::view
