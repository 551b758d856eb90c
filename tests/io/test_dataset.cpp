// ETH3D/TUM dataset folders and plain image folders.
#include <gtest/gtest.h>

#include "eval/eval_test_util.h"
#include "io/dataset.h"

namespace vge::test {
namespace {

struct SequenceCase {
  const char* folder;
  size_t frames, with_gt;
  double fx;
};
void PrintTo(const SequenceCase& c, std::ostream* os) { *os << c.folder; }

class EvalIoDatasetSequences : public ::testing::TestWithParam<SequenceCase> {};

TEST_P(EvalIoDatasetSequences, FramesGroundTruthAndCalibration) {
  const auto& c = GetParam();
  const auto ds = io::read_slam_dataset(eval_data(c.folder));
  EXPECT_EQ(ds.frames.size(), c.frames);
  EXPECT_EQ(ds.frames_with_gt(), c.with_gt);
  ASSERT_TRUE(ds.intrinsics.has_value());
  EXPECT_DOUBLE_EQ(ds.intrinsics->fx, c.fx);
  EXPECT_EQ(ds.frames[0].image.parent_path(), eval_data(c.folder) / "rgb");  // resolved against the folder
  EXPECT_EQ(ds.gt_at_frames().size(), c.with_gt);
}

INSTANTIATE_TEST_SUITE_P(SharedData, EvalIoDatasetSequences,
                         ::testing::Values(SequenceCase{"tum_fr3_office_sg17", 17, 16, 535.4},
                                           SequenceCase{"strecha_castle_p30", 30, 30, 689.87},
                                           SequenceCase{"vamr_checkerboard_s4", 184, 184, 420.506712}),
                         [](const auto& info) { return std::string(info.param.folder); });

TEST(EvalIoDataset, TumFirstFrameHasNoGroundTruth) {
  // The first frame comes 0.067 s before the first mocap sample (SOURCE.md).
  const auto ds = io::read_slam_dataset(eval_data("tum_fr3_office_sg17"));
  EXPECT_FALSE(ds.frames[0].gt.has_value());
  EXPECT_TRUE(ds.frames[1].gt.has_value());
  EXPECT_TRUE(ds.groundtruth.has_value());
  // With interpolation the frames get peer_checks' interpolated ground truth.
  const auto interp = io::read_slam_dataset(eval_data("tum_fr3_office_sg17"), {0.02, true});
  const auto want = io::read_tum_trajectory(eval_data("peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt"));
  const auto got = interp.gt_at_frames();
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_LT((got.poses[i].centre() - want.poses[i].centre()).norm(), 2e-9);
}

TEST(EvalIoDataset, DepthIsAssociatedWithRgb) {
  TempDir dir;
  write_text(dir / "rgb.txt", "# rgb\n1.000 rgb/a.png\n2.000 rgb/b.png\n3.000 rgb/c.png\n");
  write_text(dir / "depth.txt", "1.004 depth/a.png\n2.500 depth/b.png\n2.999 depth/c.png\n");
  const auto ds = io::read_slam_dataset(dir.path());
  ASSERT_EQ(ds.frames.size(), 3u);
  EXPECT_EQ(ds.frames[0].depth, dir / "depth/a.png");
  EXPECT_FALSE(ds.frames[1].depth.has_value());  // 0.5 s away
  EXPECT_EQ(ds.frames[2].depth, dir / "depth/c.png");
  EXPECT_FALSE(ds.intrinsics.has_value());
  EXPECT_EQ(ds.frames_with_gt(), 0u);
}

TEST(EvalIoDataset, PlainImageFolderSortedByName) {
  TempDir dir;
  for (const char* f : {"b.png", "a.JPG", "c.jpeg", "notes.txt"}) write_text(dir / f, "");
  const auto ds = io::open_dataset(dir.path());
  ASSERT_EQ(ds.frames.size(), 3u);
  EXPECT_EQ(ds.frames[0].image.filename(), "a.JPG");
  EXPECT_EQ(ds.frames[2].image.filename(), "c.jpeg");
  EXPECT_EQ(ds.frames[2].timestamp, 2.0);
}

TEST(EvalIoDataset, BadInputsNameTheFile) {
  TempDir dir;
  expect_error_containing([&] { io::read_slam_dataset(dir.path()); }, (dir / "rgb.txt").string() + ": cannot open");
  expect_error_containing([&] { io::open_dataset(dir.path()); }, "no .jpg/.png images");
  write_text(dir / "rgb.txt", "1.0 rgb/a.png\n");
  write_text(dir / "calibration.txt", "# fx fy cx cy\n535.4 539.2 320.1\n");
  expect_error_containing([&] { io::read_slam_dataset(dir.path()); },
                          (dir / "calibration.txt").string() + ":2: expected 4 numbers");
  write_text(dir / "calibration.txt", "535.4 539.2 320.1 247.6\n");
  write_text(dir / "groundtruth.txt", "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  expect_error_containing([&] { io::read_slam_dataset(dir.path()); }, (dir / "groundtruth.txt").string() + ":2:");
}

}  // namespace
}  // namespace vge::test
