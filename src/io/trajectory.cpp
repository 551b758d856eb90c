#include "io/trajectory.h"

#include <cstdio>
#include <string>

#include "io/atomic_file.h"
#include "io/dataset_text_lines.h"

namespace vge::io {

Trajectory read_tum_trajectory(const std::filesystem::path& file) {
  TextLines lines(file);
  Trajectory out;
  while (lines.next()) {
    const auto f = lines.fields();
    if (f.size() != 8)
      lines.fail("expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(f.size()) + " in '" +
                 lines.line() + "'");
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = lines.to_double(f[i], "number");
    const Eigen::Vector4d q(v[4], v[5], v[6], v[7]);
    if (q.norm() < kMinQuaternionNorm) lines.fail("quaternion qx qy qz qw is zero in '" + lines.line() + "'");
    out.push_back(v[0], pose_from_tum({v[1], v[2], v[3]}, quat_from_xyzw(v[4], v[5], v[6], v[7])));
  }
  if (out.empty()) throw IoError(file.string() + ": no poses (expected 'timestamp tx ty tz qx qy qz qw' lines)");
  return out;
}

void write_tum_trajectory(const std::filesystem::path& file, const Trajectory& trajectory, bool overwrite) {
  std::string text = "# timestamp tx ty tz qx qy qz qw (camera-to-world, OpenCV camera axes)\n";
  char buf[256];
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const auto& T = trajectory.poses[i].T;
    const auto q = quat_to_xyzw(Eigen::Quaterniond(T.linear()));
    const auto t = T.translation();
    std::snprintf(buf, sizeof buf, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", trajectory.stamps[i], t.x(), t.y(),
                  t.z(), q[0], q[1], q[2], q[3]);
    text += buf;
  }
  write_file_atomic(file, text, overwrite);
}

}  // namespace vge::io
