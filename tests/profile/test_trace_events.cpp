// The Chrome trace export on synthetic records (placement on the host clock, track naming,
// clamping), and the trace-format checker itself on malformed traces.
#include <gtest/gtest.h>

#include "profile/profile_test_util.h"
#include "profile/trace_events.h"
#include "profile/trace_format.h"

namespace vge::test {
namespace {

constexpr int kGpuPid = 1, kGpuTid = 1, kHostPid = 2;

std::string thread_name(const nlohmann::json& trace, int pid, int tid) {
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "M" && e["name"] == "thread_name" && e["pid"] == pid && e["tid"] == tid) return e["args"]["name"];
  return "";
}

TEST(ChromeTrace, DispatchesLandAfterTheirSubmitOnTheHostClock) {
  // Submission at host 10'000 µs: GPU clock 5'000-5'040 and 5'045-5'100. Second at host
  // 10'500: GPU 9'000-9'010. Host span "run 1" covers both, from host 9'990.
  const std::vector<DispatchRecord> recs{record("linear", "8x16x32", 40, 5000, 10000, 1e6, 4e3),
                                         record("add", "64", 55, 5045, 10000, 64, 768),
                                         record("gelu", "64", 10, 9000, 10500)};
  const std::vector<profile::HostSpan> host{{"runs", "run 1", 9990, 10600}, {"stages", "aggregator", 9995, 10550}};
  const auto trace = profile::chrome_trace(recs, host, "test device");
  EXPECT_TRUE(trace_format_problems(trace).empty());
  const auto gpu = track_events(trace, kGpuPid, kGpuTid);
  ASSERT_EQ(gpu.size(), 3u);
  // Times from the first event (the host span at 9'990).
  EXPECT_DOUBLE_EQ(gpu[0]["ts"].get<double>(), 10);
  EXPECT_DOUBLE_EQ(gpu[0]["dur"].get<double>(), 40);
  EXPECT_DOUBLE_EQ(gpu[1]["ts"].get<double>(), 55);
  EXPECT_DOUBLE_EQ(gpu[2]["ts"].get<double>(), 510);
  EXPECT_EQ(gpu[0]["name"], "linear");
  EXPECT_EQ(gpu[0]["args"]["shape"], "8x16x32");
  EXPECT_DOUBLE_EQ(gpu[0]["args"]["gflops"].get<double>(), 1e6 / 40 * 1e-3);
  EXPECT_EQ(track_events(trace, kHostPid, 1).at(0)["name"], "run 1");
  EXPECT_EQ(thread_name(trace, kHostPid, 1), "runs");
  EXPECT_EQ(thread_name(trace, kHostPid, 2), "stages");
  EXPECT_EQ(thread_name(trace, kGpuPid, kGpuTid), "queue 0: dispatches");
}

TEST(ChromeTrace, OverlappingTimestampsBecomeADisjointTrack) {
  // A begin timestamp written before the previous dispatch ended (TOP_OF_PIPE on a GPU), and
  // a second submission whose GPU-clock offset would place it inside the first.
  const std::vector<DispatchRecord> recs{record("a", "", 100, 0, 1000), record("b", "", 100, 50, 1000),
                                         record("c", "", 20, 0, 1100)};
  const auto trace = profile::chrome_trace(recs, {}, "d");
  EXPECT_TRUE(trace_format_problems(trace).empty());
  const auto gpu = track_events(trace, kGpuPid, kGpuTid);
  ASSERT_EQ(gpu.size(), 3u);
  EXPECT_DOUBLE_EQ(gpu[1]["ts"].get<double>(), 100);  // starts where a ended
  EXPECT_DOUBLE_EQ(gpu[1]["dur"].get<double>(), 50);  // ends where its end timestamp says
  EXPECT_DOUBLE_EQ(gpu[2]["ts"].get<double>(), 150);  // shifted after the first submission
  EXPECT_DOUBLE_EQ(gpu[2]["dur"].get<double>(), 20);
}

nlohmann::json event(const std::string& ph, double ts, double dur, int tid = 1) {
  return {{"name", "e"}, {"ph", ph}, {"ts", ts}, {"dur", dur}, {"pid", 1}, {"tid", tid}};
}

nlohmann::json with(std::vector<nlohmann::json> events) { return {{"traceEvents", events}}; }

TEST(TraceFormatChecker, AcceptsNestedAndAdjacentEventsAndMetadata) {
  const nlohmann::json meta{{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 1}, {"args", {{"name", "t"}}}};
  EXPECT_TRUE(trace_format_problems(with({meta, event("X", 0, 10), event("X", 2, 3), event("X", 10, 5),
                                          event("X", 0, 100, 2), event("i", 4, 0)}))
                  .empty());
}

TEST(TraceFormatChecker, FlagsEachKindOfMalformedEvent) {
  auto one = [](nlohmann::json e) { return trace_format_problems(with({std::move(e)})).size(); };
  EXPECT_EQ(trace_format_problems(nlohmann::json::array()).size(), 1u);  // no traceEvents object
  auto e = event("X", 0, 1);
  e.erase("ph");
  EXPECT_EQ(one(e), 1u);
  EXPECT_EQ(one(event("Q", 0, 1)), 1u);      // not a phase
  EXPECT_EQ(one(event("X", -1, 1)), 1u);     // negative ts
  EXPECT_EQ(one(event("X", 0, -1)), 1u);     // negative duration
  e = event("X", 0, 1);
  e["ts"] = "0";
  EXPECT_EQ(one(e), 1u);                     // ts of the wrong type
  e = event("X", 0, 1);
  e["tid"] = 1.5;
  EXPECT_EQ(one(e), 1u);                     // non-integer tid
  e = event("X", 0, 1);
  e.erase("dur");
  EXPECT_EQ(one(e), 1u);
  EXPECT_EQ(one({{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 1}}), 1u);  // no args.name
  EXPECT_EQ(one({{"name", "colour"}, {"ph", "M"}, {"pid", 1}, {"tid", 1}, {"args", {{"name", "x"}}}}), 1u);
  // Order and overlap on one track.
  EXPECT_EQ(trace_format_problems(with({event("X", 10, 1), event("X", 5, 1)})).size(), 1u);
  EXPECT_EQ(trace_format_problems(with({event("X", 0, 10), event("X", 5, 10)})).size(), 1u);
  EXPECT_TRUE(trace_format_problems(with({event("X", 0, 10), event("X", 5, 10, 2)})).empty());  // other track
}

}  // namespace
}  // namespace vge::test
