#pragma once
// The two inputs of `vggt-edge eval`, loaded and paired up. Each is either a TUM
// trajectory file or a COLMAP text model folder (cameras.txt, images.txt):
//  * TUM vs TUM: timestamp association (io/trajectory_association.h);
//  * COLMAP vs COLMAP: images paired by name;
//  * COLMAP vs TUM: the COLMAP image names must be timestamps ("1341847980.722988.png",
//    as TUM/ETH3D name their frames), then timestamp association.
#include <filesystem>
#include <string>
#include <vector>

#include "io/pose_conventions.h"
#include "io/trajectory.h"
#include "io/trajectory_association.h"

namespace vge::eval {

struct PosePairs {
  std::vector<io::CameraToWorld> gt, est;  // gt[i] and est[i] are the same frame
  std::vector<std::string> labels;         // the frame's timestamp or image name
  std::vector<double> stamps;              // the estimate's timestamps (pairing by name: 0, 1, ...)
  size_t gt_total = 0, est_total = 0;      // poses in each input before pairing
  std::string paired_by;                   // how, for the report
};

bool is_colmap_model(const std::filesystem::path& p);

// io::IoError for unreadable inputs; EvalError when nothing pairs up.
PosePairs load_pose_pairs(const std::filesystem::path& gt, const std::filesystem::path& est,
                          const io::AssociationOptions& options);

}  // namespace vge::eval
