#include "eval/pose_pairs.h"

#include <cstdio>
#include <cstdlib>
#include <map>

#include "eval/umeyama.h"
#include "io/colmap.h"

namespace vge::eval {

namespace fs = std::filesystem;

bool is_colmap_model(const fs::path& p) { return fs::is_directory(p) && fs::exists(p / "images.txt"); }

namespace {

std::string stamp_label(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", s);
  return buf;
}

// A COLMAP model as a trajectory stamped by the numbers its image names carry.
io::Trajectory colmap_as_timed(const fs::path& folder) {
  std::vector<std::string> names;
  auto t = io::colmap_trajectory(io::read_colmap_model(folder), &names);
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string stem = fs::path(names[i]).stem().string();
    char* end = nullptr;
    const double v = std::strtod(stem.c_str(), &end);
    if (stem.empty() || *end != '\0')
      throw EvalError(folder.string() + ": image '" + names[i] +
                      "' is not named by a timestamp, so it cannot be paired with a TUM trajectory");
    t.stamps[i] = v;
  }
  return t;
}

io::Trajectory load_timed(const fs::path& p) {
  return is_colmap_model(p) ? colmap_as_timed(p) : io::read_tum_trajectory(p);
}

}  // namespace

PosePairs load_pose_pairs(const fs::path& gt, const fs::path& est, const io::AssociationOptions& options) {
  PosePairs out;
  if (is_colmap_model(gt) && is_colmap_model(est)) {
    std::vector<std::string> gn, en;
    const auto g = io::colmap_trajectory(io::read_colmap_model(gt), &gn);
    const auto e = io::colmap_trajectory(io::read_colmap_model(est), &en);
    std::map<std::string, size_t> by_name;
    for (size_t i = 0; i < gn.size(); ++i) by_name[gn[i]] = i;
    for (size_t j = 0; j < en.size(); ++j) {
      const auto it = by_name.find(en[j]);
      if (it == by_name.end()) continue;
      out.gt.push_back(g.poses[it->second]);
      out.est.push_back(e.poses[j]);
      out.labels.push_back(en[j]);
      out.stamps.push_back(double(out.stamps.size()));
    }
    out.gt_total = g.size();
    out.est_total = e.size();
    out.paired_by = "image name";
  } else {
    const auto g = load_timed(gt), e = load_timed(est);
    const auto a = io::associate(g, e, options);
    out.gt = a.gt;
    out.est = a.est;
    out.stamps = a.stamps;
    for (double s : a.stamps) out.labels.push_back(stamp_label(s));
    out.gt_total = g.size();
    out.est_total = e.size();
    char buf[96];
    std::snprintf(buf, sizeof buf, "timestamp (%s, max dt %g s)", options.interpolate ? "interpolated" : "nearest",
                  options.max_dt);
    out.paired_by = buf;
  }
  if (out.gt.empty())
    throw EvalError("no poses of " + est.string() + " pair with " + gt.string() + " (paired by " +
                    (out.paired_by.empty() ? std::string("?") : out.paired_by) + ")");
  return out;
}

}  // namespace vge::eval
