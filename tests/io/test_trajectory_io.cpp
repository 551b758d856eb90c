// TUM trajectory files: real files, write/read round trip, and errors that name file:line.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "eval/eval_test_util.h"
#include "io/atomic_file.h"
#include "io/trajectory.h"

namespace vge::test {
namespace {

TEST(EvalIoTrajectory, ReadsTheTumGroundTruth) {
  const auto t = io::read_tum_trajectory(eval_data("trajectories/freiburg1_xyz-groundtruth.txt"));
  ASSERT_EQ(t.size(), 3000u);  // 3003 lines, 3 comments
  EXPECT_DOUBLE_EQ(t.stamps[0], 1305031098.6659);
  EXPECT_EQ(t.poses[0].centre(), Eigen::Vector3d(1.3563, 0.6305, 1.6380));
  // qx qy qz qw = 0.6132 0.5962 -0.3311 -0.3986, normalised on reading.
  const Eigen::Quaterniond q(t.poses[0].rotation());
  const Eigen::Quaterniond want = Eigen::Quaterniond(-0.3986, 0.6132, 0.5962, -0.3311).normalized();
  EXPECT_NEAR(std::abs(q.dot(want)), 1.0, 1e-12);
}

TEST(EvalIoTrajectory, WriteReadRoundTrip) {
  std::mt19937 gen(7);
  std::normal_distribution<double> n(0, 1);
  io::Trajectory t;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(gen), n(gen), n(gen), n(gen)).normalized();
    t.push_back(1341847980.722988 + i * 0.033, io::pose_from_tum({n(gen), n(gen), n(gen)}, q));
  }
  TempDir dir;
  io::write_tum_trajectory(dir / "t.txt", t);
  const auto back = io::read_tum_trajectory(dir / "t.txt");
  ASSERT_EQ(back.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(back.stamps[i], t.stamps[i], 5e-7);
    EXPECT_LT((back.poses[i].centre() - t.poses[i].centre()).cwiseAbs().maxCoeff(), 5e-10);
    EXPECT_LT((back.poses[i].rotation() - t.poses[i].rotation()).cwiseAbs().maxCoeff(), 5e-9);
  }
  // Camera-to-world with the TUM column order, qw >= 0.
  const std::string text = read_text(dir / "t.txt");
  EXPECT_EQ(text.rfind("# timestamp tx ty tz qx qy qz qw", 0), 0u);
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);  // the header
  while (std::getline(lines, line)) EXPECT_NE(line.substr(line.rfind(' ') + 1)[0], '-') << line;  // qw >= 0
  EXPECT_THROW(io::write_tum_trajectory(dir / "t.txt", t, /*overwrite=*/false), io::IoError);
}

struct BadFile {
  const char* name;
  const char* text;
  const char* message;  // expected in the error, after the file name
};
void PrintTo(const BadFile& b, std::ostream* os) { *os << b.name; }

class EvalIoTrajectoryBad : public ::testing::TestWithParam<BadFile> {};

TEST_P(EvalIoTrajectoryBad, ErrorNamesFileAndLine) {
  TempDir dir;
  const auto file = dir / "traj.txt";
  write_text(file, GetParam().text);
  expect_error_containing([&] { io::read_tum_trajectory(file); }, file.string() + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, EvalIoTrajectoryBad,
    ::testing::Values(
        BadFile{"seven_numbers", "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", ":3: expected 8 numbers"},
        BadFile{"nine_numbers", "1 0 0 0 0 0 0 1 5\n", ":1: expected 8 numbers"},
        BadFile{"not_a_number", "1 0 0 0 0 0 0 1\n2 0 x 0 0 0 0 1\n", ":2: bad number 'x'"},
        BadFile{"nan", "1 0 nan 0 0 0 0 1\n", ":1: bad number 'nan'"},
        BadFile{"zero_quaternion", "1 0 0 0 0 0 0 0\n", ":1: quaternion qx qy qz qw is zero"},
        BadFile{"comments_only", "# nothing\n\n", ": no poses"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(EvalIoTrajectory, MissingFileIsNamed) {
  expect_error_containing([] { io::read_tum_trajectory("/nonexistent/gt.txt"); }, "/nonexistent/gt.txt: cannot open");
}

}  // namespace
}  // namespace vge::test
