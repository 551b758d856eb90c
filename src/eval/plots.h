#pragma once
// The evaluation figures:
//  * the camera trajectory projected on the XY plane, ground truth vs the aligned
//    estimate, with a thin segment joining each associated pair (its ATE error),
//    as the VGGT paper's Fig. 3;
//  * a metric vs the number of frames, one line per selection strategy, with
//    +/- std error bars over seeds (Fig. 5/6).
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vge::eval {

// gt[i] and est_aligned[i] are associated positions (same length).
void plot_trajectory_xy(const std::filesystem::path& png, const std::vector<Eigen::Vector3d>& gt,
                        const std::vector<Eigen::Vector3d>& est_aligned, const std::string& title,
                        const std::string& unit = "m", bool overwrite = false);

struct StrategyCurve {
  std::string strategy;
  std::vector<double> frames, mean, std;  // std empty or per point
};

void plot_metric_vs_frames(const std::filesystem::path& png, const std::vector<StrategyCurve>& curves,
                           const std::string& title, const std::string& metric_label, bool overwrite = false);

}  // namespace vge::eval
