// Pairing the inputs of `vggt-edge eval`: TUM files, COLMAP models, and mixed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "eval/pose_pairs.h"
#include "eval/trajectory_metrics.h"
#include "eval_test_util.h"
#include "io/colmap.h"

namespace vge::test {
namespace {

io::ColmapModel model_of(const io::Trajectory& t, const std::vector<std::string>& names) {
  std::vector<io::ColmapExportFrame> frames;
  for (size_t i = 0; i < t.size(); ++i) frames.push_back({names[i], 640, 480, {500, 500, 320, 240}, t.poses[i]});
  return io::make_colmap_model(frames);
}

double sim3_rmse(const eval::PosePairs& p) {
  return eval::compute_ate(p.gt, p.est, eval::AlignMode::sim3).stats.rmse;
}

TEST(EvalPosePairs, ColmapModelsPairByImageName) {
  const auto gt = io::read_tum_trajectory(eval_data("peer_checks/strecha_castle_p30/groundtruth_at_frames.txt"));
  const auto est = io::read_tum_trajectory(eval_data("peer_checks/strecha_castle_p30/est_sim3_exact.txt"));
  std::vector<std::string> names;
  for (size_t i = 0; i < gt.size(); ++i) names.push_back("img_" + std::to_string(1000 + i) + ".jpg");
  TempDir dir;
  io::write_colmap_model(dir / "gt", model_of(gt, names));
  // The estimate lists its images in another order and lacks two of them.
  io::Trajectory est_part;
  std::vector<std::string> est_names;
  for (size_t i = gt.size(); i-- > 2;) {
    est_part.push_back(est.stamps[i], est.poses[i]);
    est_names.push_back(names[i]);
  }
  io::write_colmap_model(dir / "est", model_of(est_part, est_names));
  const auto pairs = eval::load_pose_pairs(dir / "gt", dir / "est", {});
  EXPECT_EQ(pairs.paired_by, "image name");
  EXPECT_EQ(pairs.gt.size(), gt.size() - 2);
  EXPECT_EQ(pairs.gt_total, gt.size());
  EXPECT_LT(sim3_rmse(pairs), 1e-8);
}

TEST(EvalPosePairs, ColmapNamedByTimestampsPairsWithTum) {
  const auto gt_file = eval_data("peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt");
  const auto est = io::read_tum_trajectory(eval_data("peer_checks/tum_fr3_office_sg17/est_sim3_exact.txt"));
  std::vector<std::string> names;
  char buf[64];
  for (double s : est.stamps) {
    std::snprintf(buf, sizeof buf, "rgb/%.6f.png", s);  // TUM's own frame names
    names.push_back(buf);
  }
  TempDir dir;
  io::write_colmap_model(dir / "est", model_of(est, names));
  const auto pairs = eval::load_pose_pairs(gt_file, dir / "est", {});
  EXPECT_EQ(pairs.gt.size(), 16u);
  EXPECT_LT(sim3_rmse(pairs), 1e-8);

  io::write_colmap_model(dir / "named", model_of(est, std::vector<std::string>(est.size(), "frame.png")));
  expect_error_containing([&] { eval::load_pose_pairs(gt_file, dir / "named", {}); }, "is not named by a timestamp");
}

TEST(EvalPosePairs, NothingInCommonIsAnError) {
  TempDir dir;
  write_text(dir / "a.txt", "1.0 0 0 0 0 0 0 1\n");
  write_text(dir / "b.txt", "5.0 0 0 0 0 0 0 1\n");
  expect_error_containing([&] { eval::load_pose_pairs(dir / "a.txt", dir / "b.txt", {}); }, "no poses of");
}

}  // namespace
}  // namespace vge::test
