// `vggt-edge infer --heads track` on the tiny fixture: queries from the inputs file or from
// --query-points (text), the track outputs written under the fixture's names and shapes, and
// clear refusals of malformed queries.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/safetensors.h"
#include "model/tiny_a_fixture.h"

namespace vge::test {
namespace {

const std::string& kDir = kTinyA;


std::filesystem::path temp(const std::string& what) {
  return std::filesystem::temp_directory_path() / ("vge_track_" + what + "_" + std::to_string(::getpid()));
}

std::string base_args(const std::filesystem::path& out) {
  return "infer --weights " + kDir + "weights.safetensors --config " + kDir + "config.json --inputs " + kDir +
         "inputs.safetensors --heads track --overwrite --out " + out.string();
}

void expect_track_outputs(const std::filesystem::path& out) {
  io::SafetensorsFile got(out), want(kDir + "outputs.safetensors");
  for (const char* name : {"track", "track_list", "vis", "conf"}) {
    ASSERT_EQ(got.info(name).shape, want.info(name).shape) << name;
    const auto g = got.to_f32(name), w = want.to_f32(name);
    double err = 0;
    for (size_t i = 0; i < w.size(); ++i) err = std::max(err, double(std::fabs(g[i] - w[i])));
    EXPECT_LE(err, 1e-2) << name;  // pixels for track*, probabilities for vis/conf
  }
}

TEST(InferTrackCli, QueriesFromInputsOrTextFile) {
  const auto out = temp("out.safetensors");
  CliResult r = run_cli(base_args(out));
  ASSERT_EQ(r.code, 0) << r.output;
  expect_track_outputs(out);

  // The same queries as text.
  const auto qfile = temp("queries.txt");
  {
    io::SafetensorsFile inputs(kDir + "inputs.safetensors");
    const auto q = inputs.to_f32("query_points");
    std::ofstream f(qfile);
    f << "# x y\n";
    for (size_t i = 0; i < q.size(); i += 2) f << std::to_string(q[i]) << " " << std::to_string(q[i + 1]) << "\n";
  }
  r = run_cli(base_args(out) + " --query-points " + qfile.string());
  ASSERT_EQ(r.code, 0) << r.output;
  expect_track_outputs(out);
  std::filesystem::remove(out);
  std::filesystem::remove(qfile);
}

// As the official model: query points in the inputs make the track head run although --heads
// does not name it (and the named heads still run).
TEST(InferTrackCli, QueryPointsInTheInputsRunTheTrackHead) {
  const auto out = temp("implied.safetensors");
  const CliResult r = run_cli("infer --weights " + kDir + "weights.safetensors --config " + kDir +
                              "config.json --inputs " + kDir + "inputs.safetensors --heads camera --overwrite --out " +
                              out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  expect_track_outputs(out);
  EXPECT_TRUE(io::SafetensorsFile(out).contains("pose_enc"));
  std::filesystem::remove(out);
}

TEST(InferTrackCli, MalformedQueryFileIsRefused) {
  const auto out = temp("bad.safetensors");
  const auto qfile = temp("bad.txt");
  { std::ofstream(qfile) << "1 2\n3 4 5\n"; }
  CliResult r = run_cli(base_args(out) + " --query-points " + qfile.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find(":2: expected \"x y\""), std::string::npos) << r.output;
  { std::ofstream(qfile) << "# nothing\n"; }
  r = run_cli(base_args(out) + " --query-points " + qfile.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("query_points must be [N, 2]"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove(qfile);
}

}  // namespace
}  // namespace vge::test
