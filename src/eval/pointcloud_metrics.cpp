#include "eval/pointcloud_metrics.h"

#include <cmath>
#include <nanoflann.hpp>

#include "eval/error_stats.h"
#include "eval/pose_auc.h"

namespace vge::eval {

namespace {

// nanoflann's dataset adaptor over a vector of points.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3d>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return points[i][int(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;  // let nanoflann compute it
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor, 3, size_t>;

}  // namespace

std::vector<double> nearest_distances(const std::vector<Eigen::Vector3d>& cloud,
                                      const std::vector<Eigen::Vector3d>& queries) {
  if (cloud.empty()) throw EvalError("nearest neighbours in an empty point cloud");
  const PointsAdaptor adaptor{cloud};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10 /* leaf size */));
  tree.buildIndex();
  std::vector<double> out(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) {
    size_t index = 0;
    double dist_sq = 0;
    tree.knnSearch(queries[i].data(), 1, &index, &dist_sq);
    out[i] = std::sqrt(dist_sq);
  }
  return out;
}

CloudComparison compare_point_clouds(const std::vector<Eigen::Vector3d>& predicted,
                                     const std::vector<Eigen::Vector3d>& gt, std::optional<double> threshold) {
  if (predicted.empty() || gt.empty()) throw EvalError("point-cloud comparison needs two non-empty clouds");
  const auto acc = nearest_distances(gt, predicted), comp = nearest_distances(predicted, gt);
  const auto a = summarize(acc), c = summarize(comp);
  CloudComparison r;
  r.predicted_points = predicted.size();
  r.gt_points = gt.size();
  r.accuracy_mean = a.mean;
  r.accuracy_median = a.median;
  r.completeness_mean = c.mean;
  r.completeness_median = c.median;
  r.chamfer = 0.5 * (a.mean + c.mean);
  if (threshold) {
    r.threshold = *threshold;
    r.precision = fraction_below(acc, *threshold);
    r.recall = fraction_below(comp, *threshold);
    const double s = *r.precision + *r.recall;
    r.fscore = s > 0 ? 2 * *r.precision * *r.recall / s : 0.0;
  }
  return r;
}

CloudComparison compare_point_clouds(const std::vector<Eigen::Vector3d>& predicted, const Sim3& alignment,
                                     const std::vector<Eigen::Vector3d>& gt, std::optional<double> threshold) {
  std::vector<Eigen::Vector3d> moved;
  moved.reserve(predicted.size());
  for (const auto& p : predicted) moved.push_back(alignment(p));
  return compare_point_clouds(moved, gt, threshold);
}

}  // namespace vge::eval
