// `vggt-edge infer` end to end on the tiny fixture: the written tensors are the
// official outputs, an existing output is not replaced without --overwrite, and a
// checkpoint that does not fit the config is refused with every problem listed.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "io/safetensors.h"
#include "model/tiny_a_fixture.h"

namespace vge::test {
namespace {

const std::string& kDir = kTinyA;

CliResult run(const std::string& args) { return run_cli(args); }

TEST(InferCli, WritesTheOfficialOutputsAndRefusesToOverwrite) {
  const auto out = std::filesystem::temp_directory_path() / ("vge_infer_" + std::to_string(::getpid()) + ".safetensors");
  std::filesystem::remove(out);
  const std::string args = "infer --weights " + kDir + "weights.safetensors --config " + kDir + "config.json --inputs " +
                           kDir + "inputs.safetensors --out " + out.string();
  CliResult r = run(args);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << "quiet on success: " << r.output;
  {
    io::SafetensorsFile got(out), want(kDir + "outputs.safetensors");
    for (const char* name : {"pose_enc", "pose_enc_list", "depth", "depth_conf", "world_points", "world_points_conf"}) {
      ASSERT_EQ(got.info(name).shape, want.info(name).shape) << name;
      const auto g = got.to_f32(name), w = want.to_f32(name);
      double err = 0, ref = 0;
      for (size_t i = 0; i < w.size(); ++i) {
        err = std::max(err, double(std::fabs(g[i] - w[i])));
        ref = std::max(ref, double(std::fabs(w[i])));
      }
      EXPECT_LE(err / ref, 1e-5) << name;
    }
  }
  r = run(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;
  EXPECT_EQ(run(args + " --overwrite").code, 0);
  std::filesystem::remove(out);
}

TEST(InferCli, MismatchedCheckpointListsTheProblems) {
  // tiny-a weights with the built-in VGGT-1B config: shapes disagree everywhere.
  CliResult r = run("infer --weights " + kDir + "weights.safetensors --inputs " + kDir + "inputs.safetensors --out /tmp/never_written.safetensors");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("mis-shaped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("aggregator.camera_token: got [1, 2, 1, 64], expected [1, 2, 1, 1024]"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists("/tmp/never_written.safetensors"));
  // A file that does not exist is bad input (1), as in every command, not a usage error.
  const CliResult missing = run("infer --weights /nonexistent.safetensors --inputs x --out y");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent.safetensors: cannot open"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace vge::test
