// Aggregation, timing check, roofline placement, profile JSON and comparison on synthetic
// records with hand-computed answers.
#include <gtest/gtest.h>

#include <cmath>

#include "profile/compare.h"
#include "profile/op_stats.h"
#include "profile/profile_data.h"
#include "profile/profile_test_util.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

using profile::OpStats;

std::vector<DispatchRecord> three_ops() {
  return {record("linear", "8x16x32", 10, 0, 0, 1e6, 4e3), record("linear", "8x16x32", 60, 0, 0, 1e6, 4e3),
          record("add", "64", 3, 0, 0, 64, 768),            record("linear", "8x16x32", 20, 0, 0, 1e6, 4e3),
          record("linear", "4x16x32", 5, 0, 0, 5e5, 2e3),   record("add", "64", 7, 0, 0, 64, 768)};
}

TEST(OpStats, AggregatesCountTotalMedianMinMaxShareAndRates) {
  const auto s = profile::aggregate_by_op_shape(three_ops());
  ASSERT_EQ(s.size(), 3u);
  // Largest total first.
  EXPECT_EQ(s[0].op, "linear");
  EXPECT_EQ(s[0].shape, "8x16x32");
  EXPECT_EQ(s[0].count, 3);
  EXPECT_DOUBLE_EQ(s[0].total_us, 90);
  EXPECT_DOUBLE_EQ(s[0].median_us, 20);
  EXPECT_DOUBLE_EQ(s[0].min_us, 10);
  EXPECT_DOUBLE_EQ(s[0].max_us, 60);
  EXPECT_DOUBLE_EQ(s[0].share, 90.0 / 105.0);
  EXPECT_DOUBLE_EQ(s[0].flops, 1e6);
  EXPECT_DOUBLE_EQ(s[0].gflops(), 3e6 / 90.0 * 1e-3);  // FLOP/µs = MFLOP/s
  EXPECT_DOUBLE_EQ(s[0].gbps(), 12e3 / 90.0 * 1e-3);
  EXPECT_EQ(s[1].op, "add");
  EXPECT_DOUBLE_EQ(s[1].median_us, 5);  // even count: mean of the middle two
  EXPECT_EQ(s[2].shape, "4x16x32");
  double shares = 0;
  for (const auto& x : s) shares += x.share;
  EXPECT_NEAR(shares, 1.0, 1e-12);
}

TEST(OpStats, ByOpMergesShapesAndSkipsUntimedRecords) {
  auto recs = three_ops();
  recs.push_back(record("linear", "8x16x32", -1));  // no timestamp: not counted
  const auto s = profile::aggregate_by_op(recs);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].op, "linear");
  EXPECT_TRUE(s[0].shape.empty());
  EXPECT_EQ(s[0].count, 4);
  EXPECT_DOUBLE_EQ(s[0].total_us, 95);
  EXPECT_DOUBLE_EQ(s[0].flops, 3.5e6 / 4);  // mean per dispatch: total FLOPs stay exact
  EXPECT_DOUBLE_EQ(s[0].gflops(), 3.5e6 / 95.0 * 1e-3);
}

TEST(TimingCheck, ComparesDurationSumWithEachSubmissionsSpan) {
  // Submission 1 (submitted at host 500): dispatches 100-140 and 150-200: span 100, sum 90.
  // Submission 2 (host 900): one dispatch 1000-1030.
  const std::vector<DispatchRecord> recs{record("a", "", 40, 100, 500), record("b", "", 50, 150, 500),
                                         record("c", "", 30, 1000, 900)};
  const auto t = profile::check_timing(recs);
  EXPECT_EQ(t.submissions, 2);
  EXPECT_EQ(t.dispatches, 3);
  EXPECT_DOUBLE_EQ(t.dispatch_sum_us, 120);
  EXPECT_DOUBLE_EQ(t.span_sum_us, 130);
  EXPECT_DOUBLE_EQ(t.ratio(), 120.0 / 130.0);
  // The 10 µs between a and b is b's launch gap; a submission's first dispatch has none.
  EXPECT_DOUBLE_EQ(t.gap_sum_us, 10);
  EXPECT_DOUBLE_EQ(t.covered(), 1.0);
  EXPECT_EQ(profile::launch_gaps(recs), (std::vector<double>{0, 10, 0}));
  const auto by_op = profile::aggregate_by_op(recs);
  for (const auto& s : by_op) EXPECT_DOUBLE_EQ(s.gap_us, s.op == "b" ? 10 : 0) << s.op;
}

TEST(Roofline, PlacesOpsEitherSideOfTheRidge) {
  profile::Roof roof;
  roof.fma_gflops = 100;
  roof.bandwidth_gbps = 10;
  EXPECT_DOUBLE_EQ(roof.ridge(), 10);
  // 1 FLOP/byte, 1 GFLOP/s achieved: memory-bound, attainable 10 GFLOP/s.
  auto p = profile::place_on_roof(1e6, 1e6, 1000, roof);
  EXPECT_TRUE(p.memory_bound);
  EXPECT_DOUBLE_EQ(p.intensity, 1);
  EXPECT_DOUBLE_EQ(p.attainable_gflops, 10);
  EXPECT_DOUBLE_EQ(p.fraction, 0.1);
  // 100 FLOP/byte at 50 GFLOP/s: compute-bound, half the peak.
  p = profile::place_on_roof(1e9, 1e7, 2e4, roof);
  EXPECT_FALSE(p.memory_bound);
  EXPECT_DOUBLE_EQ(p.fraction, 0.5);
  // A copy (no FLOPs) at 5 GB/s: half the bandwidth.
  p = profile::place_on_roof(0, 1e7, 2000, roof);
  EXPECT_TRUE(p.memory_bound);
  EXPECT_DOUBLE_EQ(p.fraction, 0.5);
  // No bytes: infinite intensity, compute-bound.
  p = profile::place_on_roof(1e6, 0, 100, roof);
  EXPECT_FALSE(p.memory_bound);
  EXPECT_TRUE(std::isinf(p.intensity));
}

profile::Profile synthetic_profile(const std::vector<DispatchRecord>& recs, int repeats) {
  profile::Profile p = profile::summarize(recs, repeats);
  p.device = "test device";
  p.workload = {{"kind", "op"}, {"op", "linear"}};
  p.roof.fma_gflops = 100;
  p.roof.bandwidth_gbps = 10;
  return p;
}

TEST(ProfileJson, RoundTripsAndRejectsOtherJson) {
  const profile::Profile p = synthetic_profile(three_ops(), 2);
  const nlohmann::json j = profile::to_json(p);
  EXPECT_EQ(j["format"], profile::kProfileFormat);
  EXPECT_EQ(j["ops"][0]["bound"], "compute");  // linear: 1e6 FLOP / 4e3 B = 250 FLOP/B > ridge 10
  EXPECT_EQ(j["ops"][1]["bound"], "memory");   // add: 64 / 768 FLOP/B
  const profile::Profile q = profile::profile_from_json(j, "mem");
  ASSERT_EQ(q.ops.size(), p.ops.size());
  for (size_t i = 0; i < p.ops.size(); ++i) {
    EXPECT_EQ(q.ops[i].op, p.ops[i].op);
    EXPECT_EQ(q.ops[i].shape, p.ops[i].shape);
    EXPECT_EQ(q.ops[i].count, p.ops[i].count);
    EXPECT_DOUBLE_EQ(q.ops[i].total_us, p.ops[i].total_us);
    EXPECT_DOUBLE_EQ(q.ops[i].flops, p.ops[i].flops);
  }
  EXPECT_EQ(q.repeats, 2);
  EXPECT_DOUBLE_EQ(q.gpu_us_per_run(), 105.0 / 2);
  EXPECT_DOUBLE_EQ(q.roof.ridge(), 10);
  EXPECT_THROW(profile::profile_from_json(nlohmann::json{{"traceEvents", nlohmann::json::array()}}, "t.json"), Error);
  nlohmann::json broken = j;
  broken["ops"][0].erase("count");
  EXPECT_THROW(profile::profile_from_json(broken, "b.json"), Error);
}

TEST(Compare, SpeedupsArePerRunAndListOpsOnEitherSide) {
  // Baseline: 2 runs, linear 8x16x32 took 90 µs in all (45/run); this: 1 run of 15 µs.
  const profile::Profile baseline = synthetic_profile(three_ops(), 2);
  const profile::Profile current =
      synthetic_profile({record("linear", "8x16x32", 15), record("gelu", "64", 4)}, 1);
  const auto c = profile::compare_profiles(current, baseline);
  EXPECT_DOUBLE_EQ(c.total.baseline_us, 52.5);
  EXPECT_DOUBLE_EQ(c.total.current_us, 19);
  ASSERT_EQ(c.by_shape.size(), 4u);
  EXPECT_EQ(c.by_shape[0].shape, "8x16x32");
  EXPECT_DOUBLE_EQ(c.by_shape[0].speedup(), 45.0 / 15.0);
  bool saw_new = false, saw_gone = false;
  for (const auto& s : c.by_shape) {
    if (s.op == "gelu") saw_new = s.baseline_us == 0 && s.speedup() == 0;
    if (s.op == "add") saw_gone = s.current_us == 0 && s.speedup() == 0;
  }
  EXPECT_TRUE(saw_new);
  EXPECT_TRUE(saw_gone);
  ASSERT_FALSE(c.by_op.empty());
  EXPECT_EQ(c.by_op[0].op, "linear");
  EXPECT_DOUBLE_EQ(c.by_op[0].speedup(), 47.5 / 15.0);
}

}  // namespace
}  // namespace vge::test
