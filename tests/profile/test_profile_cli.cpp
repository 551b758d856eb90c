// `vggt-edge profile` run as a program (the built binary, validation on): the tiny fixture
// end to end — the JSON profile, the trace file, --compare of a profile with itself — one
// op, and the usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/test_safetensors_util.h"
#include "profile/trace_format.h"
#include "support/test_data.h"

namespace vge::test {
namespace {

const std::string kDir = vge::test::data_dir().string() + "/golden/tiny-a/";

struct CliRun {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `vggt-edge profile <args>` (the environment, VGGT_EDGE_VALIDATE included, is inherited).
CliRun profile_cli(const ScratchDir& dir, const std::string& args) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + VGE_CLI + "' profile " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}

TEST(ProfileCli, TinyFixtureWritesProfileAndTraceAndComparesWithItself) {
  ScratchDir dir;
  const auto trace_path = dir / "trace.json", saved = dir / "a.json";
  const CliRun r = profile_cli(dir, "--weights '" + kDir + "weights.safetensors' --config '" + kDir +
                                     "config.json' --frames 2 --repeat 2 --roof-ms 5 --trace '" + trace_path.string() +
                                     "' --save '" + saved.string() + "' --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "vggt-edge-profile/1");
  EXPECT_EQ(j["repeats"], 2);
  EXPECT_EQ(j["workload"]["kind"], "model");
  EXPECT_GT(j["roof"]["fma_gflops"].get<double>(), 0);
  EXPECT_GT(j["roof"]["bandwidth_gbps"].get<double>(), 0);
  // At the fixture's 56x56 the launch gaps are a large share (test_profile_tiny.cpp says why):
  // the dispatches and their gaps account for the wall together. The gaps grow with the machine's
  // load (0.36 with the suite's two jobs and a third process on 2 cores, 0.62-0.84 beside one): `covered` is the check.
  const double ratio = j["timing"]["ratio"], covered = j["timing"]["covered"];
  EXPECT_GT(ratio, 0.2);
  EXPECT_LT(ratio, 1.1);
  EXPECT_NEAR(covered, 1.0, 0.01);
  ASSERT_FALSE(j["ops"].empty());
  for (const auto& op : j["ops"]) {
    EXPECT_TRUE(op["bound"] == "memory" || op["bound"] == "compute") << op.dump();
    EXPECT_GE(op["roof_fraction"].get<double>(), 0) << op.dump();
  }
  // The trace file: the format, a GPU event per dispatch.
  const auto trace = nlohmann::json::parse(slurp(trace_path));
  for (const auto& p : trace_format_problems(trace)) ADD_FAILURE() << p;
  EXPECT_EQ(int64_t(track_events(trace, 1, 1).size()), j["timing"]["dispatches"].get<int64_t>());
  EXPECT_EQ(j["trace"], trace_path.string());

  // A saved profile against itself: every speed-up is exactly 1.
  const CliRun c = profile_cli(dir, "--load '" + saved.string() + "' --compare '" + saved.string() + "' --json");
  ASSERT_EQ(c.rc, 0) << c.err;
  const auto cj = nlohmann::json::parse(c.out);
  EXPECT_DOUBLE_EQ(cj["compare"]["total"]["speedup"].get<double>(), 1.0);
  ASSERT_EQ(cj["compare"]["by_op"].size(), j["by_op"].size());
  for (const auto& s : cj["compare"]["by_shape"]) EXPECT_DOUBLE_EQ(s["speedup"].get<double>(), 1.0) << s.dump();
}

TEST(ProfileCli, OneOpCountsEveryRepetition) {
  ScratchDir dir;
  const CliRun r = profile_cli(dir, "--op layernorm --shape 64x128 --repeat 3 --warmup 1 --no-roof --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["workload"]["op"], "layernorm");
  ASSERT_EQ(j["ops"].size(), 1u);
  EXPECT_EQ(j["ops"][0]["op"], "layer_norm");
  EXPECT_EQ(j["ops"][0]["shape"], "[64, 128]");  // layer_norm labels its shape so
  EXPECT_EQ(j["ops"][0]["count"], 3);  // the warm-up is not counted
  EXPECT_DOUBLE_EQ(j["ops"][0]["flops"].get<double>(), 8.0 * 64 * 128);
  EXPECT_FALSE(j["ops"][0].contains("bound"));  // --no-roof: no placement
}

TEST(ProfileCli, UsageErrorsNameTheProblem) {
  ScratchDir dir;
  CliRun r = profile_cli(dir, "--op fft");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--op fft: unknown op (known: add, attention"), std::string::npos) << r.err;
  r = profile_cli(dir, "--op linear --shape 12x34 --no-roof");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("expected MxNxK"), std::string::npos) << r.err;
  r = profile_cli(dir, "--no-roof");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("either --weights"), std::string::npos) << r.err;
  r = profile_cli(dir, "--load '" + kDir + "config.json'");
  EXPECT_EQ(r.rc, 1);  // a file that is not a profile: bad input, not a usage error
  EXPECT_NE(r.err.find("not a vggt-edge profile"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vge::test
