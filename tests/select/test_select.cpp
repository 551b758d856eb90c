// select_frames: the k rules (k <= 0 and n = 0 are errors, k > n clamps with a warning),
// every strategy returns k distinct ascending frames and its objective, embeddings are
// validated; the contact sheet has one labelled cell per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "select/contact_sheet.h"
#include "select/select.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

using select::Strategy;

const Strategy kAll[] = {Strategy::Uniform, Strategy::Random, Strategy::KMeans, Strategy::KCenter, Strategy::OnlineKCenter};

TEST(SelectFrames, EveryStrategyGivesKDistinctFrames) {
  const auto e = random_embeddings(120, 12, test_seed());
  for (Strategy s : kAll) {
    select::SelectOptions o;
    o.strategy = s;
    o.k = 9;
    const auto r = select::select_frames(e, o, &context());
    EXPECT_EQ(r.indices.size(), 9u) << select::strategy_name(s);
    EXPECT_TRUE(distinct_ascending(r.indices, e.n)) << select::strategy_name(s);
    // k-center on the GPU reports its float radius, the others a double one.
    EXPECT_NEAR(r.covering_radius, radius_of(e, r.indices), 1e-5 * r.covering_radius) << select::strategy_name(s);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_EQ(select::parse_strategy(select::strategy_name(s)), s);
  }
}

TEST(SelectFrames, ObjectivesAreReported) {
  const auto e = random_embeddings(80, 6, test_seed());
  select::SelectOptions o;
  o.k = 6;
  o.strategy = Strategy::KMeans;
  const auto km = select::select_frames(e, o, nullptr);
  EXPECT_EQ(km.objective_name, "inertia");
  EXPECT_GT(km.objective, 0);
  o.strategy = Strategy::KCenter;
  o.metric = select::Metric::Embedding;
  const auto kc = select::select_frames(e, o, nullptr);
  EXPECT_EQ(kc.objective_name, "covering_radius");
  EXPECT_EQ(kc.details["backend"], "cpu");
  o.strategy = Strategy::OnlineKCenter;
  const auto on = select::select_frames(e, o, nullptr);
  EXPECT_NEAR(on.details["offline_kcenter_radius"].get<double>(), kc.covering_radius, 1e-9);
  EXPECT_LE(on.covering_radius, on.details["radius_bound"].get<double>() + 1e-9);
  // Farthest-first is a 2-approximation, so the online radius cannot beat half of it.
  EXPECT_GE(on.covering_radius, kc.covering_radius / 2 - 1e-9);

  // The path metric (the default): its objective is the path radius, exact, so no other
  // strategy covers the path better; every result reports both objectives.
  o.metric = select::Metric::Path;
  o.strategy = Strategy::KCenter;
  const auto kp = select::select_frames(e, o, nullptr);
  EXPECT_EQ(kp.objective_name, "path_radius");
  EXPECT_EQ(kp.objective, kp.path_radius);
  EXPECT_NEAR(kp.covering_radius, radius_of(e, kp.indices), 1e-9);
  for (Strategy s : kAll) {
    o.strategy = s;
    const auto r = select::select_frames(e, o, nullptr);
    EXPECT_GE(r.path_radius, kp.path_radius - 1e-12) << select::strategy_name(s);
    EXPECT_GT(r.path_mean, 0) << select::strategy_name(s);
    EXPECT_GE(r.max_gap_frames, 1) << select::strategy_name(s);
  }
  o.strategy = Strategy::OnlineKCenter;
  const auto op = select::select_frames(e, o, nullptr);
  EXPECT_NEAR(op.details["offline_kcenter_path_radius"].get<double>(), kp.path_radius, 1e-9);
}

TEST(SelectFrames, StrategySpecsNameAMetric) {
  EXPECT_EQ(select::parse_strategy_spec("kcenter").metric, select::Metric::Path);
  const auto spec = select::parse_strategy_spec("online-kcenter:embedding");
  EXPECT_EQ(spec.strategy, Strategy::OnlineKCenter);
  EXPECT_EQ(spec.metric, select::Metric::Embedding);
  EXPECT_THROW(select::parse_strategy_spec("uniform:path"), UsageError);
  EXPECT_THROW(select::parse_strategy_spec("kcenter:time"), UsageError);
  EXPECT_THROW(select::parse_metric("geodesic"), UsageError);
}

TEST(SelectFrames, KRules) {
  const auto e = random_embeddings(5, 3, 1);
  select::SelectOptions o;
  o.strategy = Strategy::Uniform;
  o.k = 0;
  EXPECT_THROW(select::select_frames(e, o, nullptr), Error);
  o.k = -3;
  EXPECT_THROW(select::select_frames(e, o, nullptr), Error);
  o.k = 8;
  for (Strategy s : kAll) {
    o.strategy = s;
    const auto r = select::select_frames(e, o, nullptr);
    EXPECT_EQ(r.k, 5);
    EXPECT_EQ(r.k_requested, 8);
    EXPECT_EQ(r.indices, (std::vector<int64_t>{0, 1, 2, 3, 4})) << select::strategy_name(s);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("selecting all 5"), std::string::npos);
    EXPECT_EQ(r.covering_radius, 0.0);
  }
  select::Embeddings none;
  none.dim = 3;
  o.k = 1;
  EXPECT_THROW(select::select_frames(none, o, nullptr), Error) << "n = 0";
  auto bad = e;
  bad.data[4] = NAN;
  EXPECT_THROW(select::select_frames(bad, o, nullptr), Error);
  EXPECT_THROW(select::parse_strategy("greedy"), Error);
}

TEST(SelectFrames, DuplicateFramesStillGiveKDistinct) {
  select::Embeddings e = random_embeddings(2, 4, test_seed());
  for (int i = 0; i < 4; ++i) e.data.insert(e.data.end(), e.data.begin(), e.data.begin() + 8);
  e.n = 10;
  for (Strategy s : kAll) {
    select::SelectOptions o;
    o.strategy = s;
    o.k = 6;
    const auto r = select::select_frames(e, o, &context());
    EXPECT_TRUE(distinct_ascending(r.indices, e.n)) << select::strategy_name(s);
    EXPECT_EQ(r.indices.size(), 6u) << select::strategy_name(s);
  }
}

TEST(SelectContactSheet, OneLabelledCellPerFrame) {
  std::vector<select::SheetTile> tiles;
  for (int i = 0; i < 5; ++i) tiles.push_back({cv::Mat(40 + 10 * i, 60, CV_8UC3, cv::Scalar(0, 200, 0)), "#" + std::to_string(i)});
  const cv::Mat sheet = select::make_contact_sheet(tiles, 100);
  // 5 frames: 3 columns x 2 rows of 100 x 75 cells, a label strip and 4 px gaps.
  EXPECT_EQ(sheet.cols, 3 * 104 + 4);
  EXPECT_EQ(sheet.rows, 2 * (75 + 16 + 4) + 4);
  EXPECT_EQ(sheet.at<cv::Vec3b>(4 + 37, 4 + 50), cv::Vec3b(0, 200, 0)) << "the first frame fills its cell's centre";
  EXPECT_THROW(select::make_contact_sheet({}), Error);
  const auto p = std::filesystem::temp_directory_path() / ("vge_sheet_" + std::to_string(::getpid()) + ".png");
  select::write_contact_sheet(p, sheet);
  EXPECT_EQ(cv::imread(p.string()).size(), sheet.size());
  std::filesystem::remove(p);
  EXPECT_THROW(select::write_contact_sheet(p.string() + ".nope", sheet), Error);
}

}  // namespace
}  // namespace vge::test
