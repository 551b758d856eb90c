#pragma once
// Least-squares similarity alignment of corresponding points (Umeyama, PAMI 1991),
// the step before every trajectory and point-cloud metric. Written to match evo's
// geometry.umeyama_alignment term for term, so aligned errors agree with evo.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/pose_conventions.h"
#include "vggt_edge/error.h"

namespace vge::eval {

// Inputs that no metric can be computed from (too few or degenerate points, bad options).
class EvalError : public Error {
 public:
  using Error::Error;
};

// x -> scale * R * x + t
struct Sim3 {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
  // A camera pose moved with the world: rotation R * R_c, centre mapped as a point.
  io::CameraToWorld operator()(const io::CameraToWorld& pose) const;
};

enum class AlignMode {
  none,  // compare as given
  se3,   // rotation + translation (evo -a)
  sim3,  // rotation + translation + scale (evo -a --correct_scale); monocular / VGGT output
};
AlignMode parse_align_mode(const std::string& s);  // "none" | "se3" | "sim3"; EvalError otherwise
const char* align_mode_name(AlignMode m);

// The transform mapping `from` onto `to` (same length, index = correspondence).
// none: identity. se3/sim3 need 3 points that are not collinear (as evo): EvalError otherwise.
Sim3 umeyama_alignment(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to, AlignMode mode);

}  // namespace vge::eval
