// ATE against evo on every trajectory of tests/data/eval/{trajectories,peer_checks}.
//
// Expected values: evo_ape's pipeline (file_interface.read_tum_trajectory_file,
// sync.associate_trajectories with max_diff 0.01, geometry.umeyama_alignment,
// APE translation_part RMSE) transcribed line by line to numpy and run on these
// files, because evo itself cannot be installed on this machine (no PyPI). The
// `_tum002` cases use the TUM tools' 0.02 s greedy association (associate.py),
// our default window. "se3" = evo_ape -a, "sim3" = evo_ape -a --correct_scale.
// Agreement is required to 6 decimals.
#include <gtest/gtest.h>

#include "eval/trajectory_metrics.h"
#include "eval/pose_pairs.h"
#include "eval/umeyama.h"
#include "eval_test_util.h"
#include "io/trajectory.h"
#include "io/trajectory_association.h"

namespace vge::test {
namespace {

struct EvoCase {
  const char* name;
  const char* gt;
  const char* est;
  double max_dt;
  size_t pairs;
  double se3_rmse, sim3_rmse, sim3_mean, sim3_max;
};
void PrintTo(const EvoCase& c, std::ostream* os) { *os << c.name; }

const EvoCase kCases[] = {
    {"fr1_xyz_rgbdslam", "trajectories/freiburg1_xyz-groundtruth.txt", "trajectories/freiburg1_xyz-rgbdslam.txt", 0.01, 785, 0.013470089, 0.013389385, 0.011986890, 0.034846145},
    {"fr1_xyz_orb_mono", "trajectories/freiburg1_xyz-groundtruth.txt", "trajectories/freiburg1_xyz-ORB_kf_mono.txt", 0.01, 32, 0.024301632, 0.009754582, 0.008218699, 0.027924002},
    {"fr2_desk_orb", "trajectories/fr2_desk_groundtruth.txt", "trajectories/fr2_desk_ORB.txt", 0.01, 2174, 0.008118978, 0.006123163, 0.005586197, 0.021476786},
    {"tum_est_se3_noise", "peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt", "peer_checks/tum_fr3_office_sg17/est_se3_noise.txt", 0.01, 16, 0.016684031, 0.015449491, 0.013899983, 0.026422262},
    {"tum_fullgt_est_se3_noise", "tum_fr3_office_sg17/groundtruth.txt", "peer_checks/tum_fr3_office_sg17/est_se3_noise.txt", 0.01, 16, 0.016527348, 0.015283994, 0.013827852, 0.026326200},
    {"tum_est_sim3_noise", "peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt", "peer_checks/tum_fr3_office_sg17/est_sim3_noise.txt", 0.01, 16, 0.645972701, 0.015449491, 0.013899983, 0.026422263},
    {"tum_fullgt_est_sim3_noise", "tum_fr3_office_sg17/groundtruth.txt", "peer_checks/tum_fr3_office_sg17/est_sim3_noise.txt", 0.01, 16, 0.645978085, 0.015283994, 0.013827852, 0.026326201},
    {"tum_est_sim3_exact", "peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt", "peer_checks/tum_fr3_office_sg17/est_sim3_exact.txt", 0.01, 16, 0.648983111, 0.000000001, 0.000000001, 0.000000002},
    {"tum_fullgt_est_sim3_exact", "tum_fr3_office_sg17/groundtruth.txt", "peer_checks/tum_fr3_office_sg17/est_sim3_exact.txt", 0.01, 16, 0.648990817, 0.000944439, 0.000793922, 0.001616358},
    {"castle_est_se3_noise", "peer_checks/strecha_castle_p30/groundtruth_at_frames.txt", "peer_checks/strecha_castle_p30/est_se3_noise.txt", 0.01, 30, 0.080417192, 0.077718540, 0.070544863, 0.144816598},
    {"castle_fullgt_est_se3_noise", "strecha_castle_p30/groundtruth.txt", "peer_checks/strecha_castle_p30/est_se3_noise.txt", 0.01, 30, 0.080417192, 0.077718540, 0.070544863, 0.144816598},
    {"castle_est_sim3_noise", "peer_checks/strecha_castle_p30/groundtruth_at_frames.txt", "peer_checks/strecha_castle_p30/est_sim3_noise.txt", 0.01, 30, 9.705976782, 0.077718540, 0.070544863, 0.144816596},
    {"castle_fullgt_est_sim3_noise", "strecha_castle_p30/groundtruth.txt", "peer_checks/strecha_castle_p30/est_sim3_noise.txt", 0.01, 30, 9.705976782, 0.077718540, 0.070544863, 0.144816596},
    {"castle_est_sim3_exact", "peer_checks/strecha_castle_p30/groundtruth_at_frames.txt", "peer_checks/strecha_castle_p30/est_sim3_exact.txt", 0.01, 30, 9.716072333, 0.000000001, 0.000000001, 0.000000001},
    {"castle_fullgt_est_sim3_exact", "strecha_castle_p30/groundtruth.txt", "peer_checks/strecha_castle_p30/est_sim3_exact.txt", 0.01, 30, 9.716072333, 0.000000001, 0.000000001, 0.000000001},
    {"vamr_est_se3_noise", "peer_checks/vamr_checkerboard_s4/groundtruth_at_frames.txt", "peer_checks/vamr_checkerboard_s4/est_se3_noise.txt", 0.01, 184, 0.003438795, 0.003435354, 0.003190004, 0.007430545},
    {"vamr_fullgt_est_se3_noise", "vamr_checkerboard_s4/groundtruth.txt", "peer_checks/vamr_checkerboard_s4/est_se3_noise.txt", 0.01, 184, 0.003438795, 0.003435354, 0.003190004, 0.007430545},
    {"vamr_est_sim3_noise", "peer_checks/vamr_checkerboard_s4/groundtruth_at_frames.txt", "peer_checks/vamr_checkerboard_s4/est_sim3_noise.txt", 0.01, 184, 0.035015062, 0.003435354, 0.003190004, 0.007430545},
    {"vamr_fullgt_est_sim3_noise", "vamr_checkerboard_s4/groundtruth.txt", "peer_checks/vamr_checkerboard_s4/est_sim3_noise.txt", 0.01, 184, 0.035015062, 0.003435354, 0.003190004, 0.007430545},
    {"vamr_est_sim3_exact", "peer_checks/vamr_checkerboard_s4/groundtruth_at_frames.txt", "peer_checks/vamr_checkerboard_s4/est_sim3_exact.txt", 0.01, 184, 0.034965248, 0.000000001, 0.000000001, 0.000000002},
    {"vamr_fullgt_est_sim3_exact", "vamr_checkerboard_s4/groundtruth.txt", "peer_checks/vamr_checkerboard_s4/est_sim3_exact.txt", 0.01, 184, 0.034965248, 0.000000001, 0.000000001, 0.000000002},
    {"vamr_subset8_est_sim3_noise", "peer_checks/vamr_checkerboard_s4/subset8_groundtruth_at_frames.txt", "peer_checks/vamr_checkerboard_s4/subset8_est_sim3_noise.txt", 0.01, 8, 0.035855761, 0.002838818, 0.002653041, 0.003775814},
    {"vamr_fullgt_subset8_est_sim3_noise", "vamr_checkerboard_s4/groundtruth.txt", "peer_checks/vamr_checkerboard_s4/subset8_est_sim3_noise.txt", 0.01, 8, 0.035855761, 0.002838818, 0.002653041, 0.003775814},
    {"fr1_xyz_rgbdslam_tum002", "trajectories/freiburg1_xyz-groundtruth.txt", "trajectories/freiburg1_xyz-rgbdslam.txt", 0.02, 786, 0.013473468, 0.013394055, 0.011992930, 0.034809963},
    {"fr1_xyz_orb_mono_tum002", "trajectories/freiburg1_xyz-groundtruth.txt", "trajectories/freiburg1_xyz-ORB_kf_mono.txt", 0.02, 32, 0.024301632, 0.009754582, 0.008218699, 0.027924002},
    {"fr2_desk_orb_tum002", "trajectories/fr2_desk_groundtruth.txt", "trajectories/fr2_desk_ORB.txt", 0.02, 2223, 0.008143967, 0.006185673, 0.005640022, 0.021569501},
};

constexpr double kSixDecimals = 5e-7;

class EvalAteVsEvo : public ::testing::TestWithParam<EvoCase> {};

TEST_P(EvalAteVsEvo, Se3AndSim3RmseAgreeTo6Decimals) {
  const auto& c = GetParam();
  const auto pairs = eval::load_pose_pairs(eval_data(c.gt), eval_data(c.est), io::AssociationOptions{c.max_dt, false});
  ASSERT_EQ(pairs.gt.size(), c.pairs);
  const auto se3 = eval::compute_ate(pairs.gt, pairs.est, eval::AlignMode::se3);
  const auto sim3 = eval::compute_ate(pairs.gt, pairs.est, eval::AlignMode::sim3);
  EXPECT_NEAR(se3.stats.rmse, c.se3_rmse, kSixDecimals);
  EXPECT_NEAR(sim3.stats.rmse, c.sim3_rmse, kSixDecimals);
  EXPECT_NEAR(sim3.stats.mean, c.sim3_mean, kSixDecimals);
  EXPECT_NEAR(sim3.stats.max, c.sim3_max, kSixDecimals);
  EXPECT_DOUBLE_EQ(se3.alignment.scale, 1.0);
}

INSTANTIATE_TEST_SUITE_P(EvoCases, EvalAteVsEvo, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// The exact-Sim(3) copies: aligned with Sim(3) the error vanishes (the files hold
// 9 decimals, so "vanishes" is ~1e-9), and the recovered scale is the 0.5 applied.
class EvalAteExactCopy : public ::testing::TestWithParam<const char*> {};

TEST_P(EvalAteExactCopy, Sim3AlignedIsZeroAndScaleIsRecovered) {
  const std::string seq = GetParam();
  const auto pairs = eval::load_pose_pairs(eval_data("peer_checks/" + seq + "/groundtruth_at_frames.txt"),
                                           eval_data("peer_checks/" + seq + "/est_sim3_exact.txt"), {});
  const auto ate = eval::compute_ate(pairs.gt, pairs.est, eval::AlignMode::sim3);
  EXPECT_LT(ate.stats.max, 1e-8);
  EXPECT_NEAR(ate.alignment.scale, 2.0, 1e-8);  // estimate = 0.5 x GT, so est -> GT scales by 2
}

INSTANTIATE_TEST_SUITE_P(PeerChecks, EvalAteExactCopy,
                         ::testing::Values("tum_fr3_office_sg17", "strecha_castle_p30", "vamr_checkerboard_s4"));

// Interpolating the 100 Hz TUM ground truth ourselves at the frame stamps gives the
// GT that peer_checks was built from, so the exact copy aligns to ~0 from the raw file too.
TEST(EvalAteInterpolated, RawTumGroundTruthInterpolatedMatchesExactCopy) {
  const auto pairs = eval::load_pose_pairs(eval_data("tum_fr3_office_sg17/groundtruth.txt"),
                                           eval_data("peer_checks/tum_fr3_office_sg17/est_sim3_exact.txt"),
                                           io::AssociationOptions{0.02, true});
  ASSERT_EQ(pairs.gt.size(), 16u);
  EXPECT_LT(eval::compute_ate(pairs.gt, pairs.est, eval::AlignMode::sim3).stats.max, 1e-6);
}

TEST(EvalAteErrors, MismatchedOrEmptyInputsAreRejected) {
  std::vector<io::CameraToWorld> three(3), two(2);
  expect_error_containing([&] { eval::compute_ate(three, two, eval::AlignMode::none); }, "3 ground truth vs 2");
  expect_error_containing([&] { eval::compute_ate({}, {}, eval::AlignMode::none); }, "no associated poses");
}

}  // namespace
}  // namespace vge::test
